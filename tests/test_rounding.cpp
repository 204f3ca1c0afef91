// round_half_away (util/rounding.h) is std::lround: on the halves and their neighbours one
// ulp either side, where adding 0.5 first would round wrongly, on both signs, and on random
// values across the ranges the quantiser and the gradient bytes round.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "util/rounding.h"

namespace voltex {
namespace {

void expect_lround(double x) { ASSERT_EQ(round_half_away(x), std::lround(x)) << std::hexfloat << x; }

TEST(Rounding, HalfAwayIsLroundAtEveryHalfAndOneUlpAside) {
    const double inf = std::numeric_limits<double>::infinity();
    for (int k = -70000; k <= 70000; ++k) {
        const double half = k + 0.5;
        for (double x : {half, std::nextafter(half, inf), std::nextafter(half, -inf), double(k),
                         std::nextafter(double(k), inf), std::nextafter(double(k), -inf)})
            expect_lround(x);
    }
    // Where x + 0.5 rounds up to the next integer in double.
    expect_lround(0.49999999999999994);
    expect_lround(-0.49999999999999994);
    expect_lround(4503599627370495.5);  // 2^52 - 0.5
    expect_lround(0.0);
    expect_lround(-0.0);
}

TEST(Rounding, HalfAwayIsLroundOnRandomValues) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> wide(-70000.0, 70000.0), narrow(-2.0, 2.0);
    for (int i = 0; i < 1000000; ++i) {
        expect_lround(wide(rng));
        expect_lround(narrow(rng));
    }
}

}  // namespace
}  // namespace voltex
