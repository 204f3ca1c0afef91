// std::lround without the library call, for the per-voxel loops that round (quantising
// scalars, gradient bytes): GCC calls libm's lround for every voxel, a few nanoseconds each,
// more than the rest of such a loop. (A float rounds faster by volume.h's representable_as.)
#pragma once
#include <cstdint>

namespace voltex {

// The integer nearest x, halves away from zero: std::lround(x) for finite |x| < 2^52. The
// truncation is exact, and so is x minus it (the fraction), so comparing the fraction with a
// half decides exactly; x + 0.5 would round first (0.49999999999999994 + 0.5 is 1 in double).
inline int64_t round_half_away(double x) {
    const int64_t t = int64_t(x);
    const double fraction = x - double(t);
    return t + (fraction >= 0.5) - (fraction <= -0.5);
}

}  // namespace voltex
