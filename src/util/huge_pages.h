// Large buffers backed by transparent huge pages where the kernel offers them on request
// ("madvise" mode, as on Debian's defaults): a 2 GiB volume then takes about a thousand page
// faults instead of half a million. Page faults are what filling fresh memory costs most on
// virtual machines (measured: a third of reading the MRI brain was the kernel's fault path);
// the bytes are the same either way.
#pragma once
#include <cstddef>
#include <type_traits>
#include <vector>

namespace voltex {

class WorkerPool;

// Asks for huge pages over the whole 2 MiB pages inside [p, p + bytes); nothing for small
// ranges or where the system has no such advice.
void advise_huge_pages(void* p, std::size_t bytes);

// Writes a zero byte into every 4 KiB page of [p, p + bytes) on the pool's threads, so the
// kernel's clearing of fresh pages (the first touch) is shared among them instead of falling
// to the thread that value-initialises the storage: a fifth of preparing the four-volume
// scene was that clearing, on one thread, for the 460 MiB of a resampled CT.
void touch_pages(void* p, std::size_t bytes, WorkerPool& pool);

// v.resize(n) with the new storage advised first (value-initialised as resize does). With a
// pool, the fresh storage is first touched on its threads (touch_pages).
template <typename T, typename A>
void resize_huge(std::vector<T, A>& v, std::size_t n, WorkerPool* pool = nullptr) {
    static_assert(std::is_trivially_copyable_v<T>, "resize_huge: storage touched as bytes");
    if (n > v.capacity()) {
        std::vector<T, A> fresh;
        fresh.reserve(n);
        advise_huge_pages(fresh.data(), n * sizeof(T));
        if (pool && v.empty()) touch_pages(fresh.data(), n * sizeof(T), *pool);
        fresh.assign(v.begin(), v.end());
        v.swap(fresh);
    }
    v.resize(n);
}

}  // namespace voltex
