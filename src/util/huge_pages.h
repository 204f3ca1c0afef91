// Large buffers backed by transparent huge pages where the kernel offers them on request
// ("madvise" mode, as on Debian's defaults): a 2 GiB volume then takes about a thousand page
// faults instead of half a million. Page faults are what filling fresh memory costs most on
// virtual machines (measured: a third of reading the MRI brain was the kernel's fault path);
// the bytes are the same either way.
#pragma once
#include <cstddef>
#include <vector>

namespace voltex {

// Asks for huge pages over the whole 2 MiB pages inside [p, p + bytes); nothing for small
// ranges or where the system has no such advice.
void advise_huge_pages(void* p, std::size_t bytes);

// v.resize(n) with the new storage advised first (value-initialised as resize does).
template <typename T, typename A>
void resize_huge(std::vector<T, A>& v, std::size_t n) {
    if (n > v.capacity()) {
        std::vector<T, A> fresh;
        fresh.reserve(n);
        advise_huge_pages(fresh.data(), n * sizeof(T));
        fresh.assign(v.begin(), v.end());
        v.swap(fresh);
    }
    v.resize(n);
}

}  // namespace voltex
