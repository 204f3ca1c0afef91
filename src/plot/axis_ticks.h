// Axis ranges and tick marks that read well: linear ticks on 1-2-5 steps, log ticks on
// decades (with 2 and 5 added when few decades are visible), and tick labels with no more
// digits than the step needs.
#pragma once
#include <string>
#include <vector>

namespace voltex {

struct Tick {
    double value = 0;
    std::string label;  // empty for minor ticks, which get a short mark and no grid line
};

struct Axis {
    double lo = 0, hi = 1;  // visible range in data units (both > 0 on a log axis)
    bool log = false;
    std::vector<Tick> ticks;  // ascending, all within [lo, hi]

    // Position of `v` along the axis: 0 at lo, 1 at hi (outside [0, 1] for values outside).
    double fraction(double v) const;
};

struct AxisOptions {
    bool log = false;
    double pad = 0.05;          // empty margin beyond the data, as a fraction of the span
    bool include_zero = false;  // linear only: stretch the range to 0 and pad only away from it
    int target_ticks = 6;       // roughly how many labelled ticks to aim for
};

// An axis covering [data_min, data_max]. On a log axis non-positive values must already be
// left out. With no usable data (min > max, or not finite) the axis is [0, 1] or [1, 10].
Axis make_axis(double data_min, double data_max, const AxisOptions& options);

// The 1-2-5 step (1, 2 or 5 times a power of ten) nearest to span / target.
double nice_step(double span, int target);

// A tick label: as many decimals as `step` needs ("0.25" for step 0.05, "1500" for step 500),
// and exponent form ("2e6", "1.5e-4") for very large or very small magnitudes.
std::string format_tick(double value, double step);

// A value printed with about three significant digits, as for a bar's value label.
std::string format_value(double value);

}  // namespace voltex
