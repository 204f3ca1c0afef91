#include "util/huge_pages.h"

#include <cstdint>

#include "util/worker_pool.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace voltex {
namespace {
constexpr std::size_t kHugePage = std::size_t(2) << 20;
}  // namespace

void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = kHugePage;
    // One huge page saves 511 page faults, milliseconds on a virtual machine, for one call.
    if (bytes < kHuge) return;
    const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only: errors ignored
#else
    (void)p, (void)bytes;
#endif
}

void touch_pages(void* p, std::size_t bytes, WorkerPool& pool) {
    constexpr std::size_t kPage = 4096;
    if (bytes < kHugePage) return;  // small: not worth the threads' wake-up
    auto* bytes_at = static_cast<volatile unsigned char*>(p);
    const std::size_t pages = (bytes + kPage - 1) / kPage;
    pool.parallel_for(pages, 512, [&](std::size_t begin, std::size_t end) {  // 2 MiB a chunk
        for (std::size_t i = begin; i < end; ++i) bytes_at[i * kPage] = 0;
    });
}

}  // namespace voltex
