// The process's resident memory as the kernel counts it: what `--stats` reports per stage, so
// that host memory is measured, not estimated. On lavapipe, device memory is host memory and
// is counted here too. The kernel sums per-thread counters lazily, so two readings can be off
// by up to 64 pages a thread (a peak read later may even show a little less).
#pragma once
#include <cstdint>

namespace voltex {

struct ResidentMemory {
    uint64_t current = 0;  // bytes resident now (VmRSS)
    uint64_t peak = 0;     // the most resident at any time so far (VmHWM)
};

// From /proc/self/status; zeros where it cannot be read (not Linux).
ResidentMemory resident_memory();

}  // namespace voltex
