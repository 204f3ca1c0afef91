#include "plot/axis_ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace voltex {
namespace {

// "1.50e+06" -> "1.5e6": the C exponent form with the noise removed.
std::string tidy_exponent_form(double value, int decimals) {
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.*e", decimals, value);
    std::string s = buf;
    std::size_t e = s.find('e');
    std::string mantissa = s.substr(0, e);
    if (mantissa.find('.') != std::string::npos) {
        while (mantissa.back() == '0') mantissa.pop_back();
        if (mantissa.back() == '.') mantissa.pop_back();
    }
    return mantissa + "e" + std::to_string(std::stoi(s.substr(e + 1)));
}

bool needs_exponent(double magnitude) { return magnitude >= 1e6 || magnitude < 1e-3; }

void add_linear_ticks(Axis& axis, double step) {
    double first = std::ceil(axis.lo / step - 1e-9);
    double last = std::floor(axis.hi / step + 1e-9);
    for (double i = first; i <= last; ++i) {
        double v = i * step;  // multiplying, not accumulating, keeps 0.3 from being 0.30000004
        if (std::abs(v) < step * 1e-9) v = 0;
        axis.ticks.push_back({v, format_tick(v, step)});
    }
}

Axis make_linear(double lo, double hi, const AxisOptions& o) {
    if (o.include_zero) lo = std::min(lo, 0.0), hi = std::max(hi, 0.0);
    if (hi == lo) {
        // A flat series: centre it in a range of sensible size. (With include_zero, equal
        // ends can only both be zero.)
        double half = lo == 0 ? 1 : std::abs(lo) * 0.5;
        if (o.include_zero) {
            hi = 1;
        } else {
            lo -= half, hi += half;
        }
    }
    double span = hi - lo;
    // Zero stays on the frame when asked for, as the base of bars should.
    if (!(o.include_zero && lo == 0)) lo -= span * o.pad;
    if (!(o.include_zero && hi == 0)) hi += span * o.pad;
    Axis axis{lo, hi, false, {}};
    add_linear_ticks(axis, nice_step(hi - lo, o.target_ticks));
    return axis;
}

Axis make_log(double lo, double hi, const AxisOptions& o) {
    double llo = std::log10(lo), lhi = std::log10(hi);
    if (lhi == llo) llo -= 0.5, lhi += 0.5;
    double span = lhi - llo;
    llo -= span * o.pad, lhi += span * o.pad;
    Axis axis{std::pow(10.0, llo), std::pow(10.0, lhi), true, {}};

    int first = int(std::ceil(llo - 1e-9)), last = int(std::floor(lhi + 1e-9));
    int decades = last - first + 1;
    if (decades >= 3) {
        // Label every decade, or every second, third... if there are too many to fit.
        int stride = std::max(1, (decades + o.target_ticks) / (o.target_ticks + 1));
        // One style per axis: "1e-6 ... 1e9" rather than "1e-6, 0.1, 10000, 1e9".
        bool exponents =
            needs_exponent(std::pow(10.0, first)) || needs_exponent(std::pow(10.0, last));
        for (int k = first; k <= last; ++k) {
            double v = std::pow(10.0, k);
            std::string label;
            if ((k - first) % stride == 0) {
                label = exponents ? "1e" + std::to_string(k) : format_tick(v, v);
            }
            axis.ticks.push_back({v, label});
            if (stride == 1) {
                for (int m = 2; m <= 9; ++m) {
                    double minor = m * v;
                    if (minor <= axis.hi) axis.ticks.push_back({minor, ""});
                }
            }
        }
        for (int m = 2; m <= 9 && stride == 1; ++m) {  // minor ticks below the first decade
            double minor = m * std::pow(10.0, first - 1);
            if (minor >= axis.lo) axis.ticks.push_back({minor, ""});
        }
    } else if (lhi - llo >= 0.8) {
        // Few decades: 1-2-5 in each, so the axis still has a handful of labels.
        for (int k = first - 1; k <= last; ++k) {
            for (int m : {1, 2, 5}) {
                double v = m * std::pow(10.0, k);
                if (v >= axis.lo && v <= axis.hi) axis.ticks.push_back({v, format_tick(v, v)});
            }
        }
    } else {
        // Less than a decade: plain linear steps look best, placed on the log scale.
        add_linear_ticks(axis, nice_step(axis.hi - axis.lo, o.target_ticks));
        axis.ticks.erase(std::remove_if(axis.ticks.begin(), axis.ticks.end(),
                                        [](const Tick& t) { return t.value <= 0; }),
                         axis.ticks.end());
    }
    std::sort(axis.ticks.begin(), axis.ticks.end(),
              [](const Tick& a, const Tick& b) { return a.value < b.value; });
    return axis;
}

}  // namespace

double Axis::fraction(double v) const {
    if (log) return (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
    return (v - lo) / (hi - lo);
}

double nice_step(double span, int target) {
    double raw = span / std::max(target, 1);
    if (!(raw > 0) || !std::isfinite(raw)) return 1;
    double power = std::pow(10.0, std::floor(std::log10(raw)));
    double f = raw / power;
    // Round to the nearest of 1, 2, 5, 10 (thresholds near their geometric means).
    double nice = f < 1.5 ? 1 : f < 3.0 ? 2 : f < 7.0 ? 5 : 10;
    return nice * power;
}

Axis make_axis(double data_min, double data_max, const AxisOptions& options) {
    bool usable = std::isfinite(data_min) && std::isfinite(data_max) && data_min <= data_max;
    if (options.log) {
        if (!usable || data_min <= 0) {
            return make_log(1, 10, {true, 0, false, options.target_ticks});
        }
        return make_log(data_min, data_max, options);
    }
    if (!usable) return make_linear(0, 1, {false, 0, false, options.target_ticks});
    return make_linear(data_min, data_max, options);
}

std::string format_tick(double value, double step) {
    if (value == 0) value = 0;  // -0 would print as "-0.0"
    double magnitude = std::abs(value);
    if (value != 0 && needs_exponent(magnitude)) {
        // Enough mantissa digits to tell neighbouring ticks apart.
        int digits = int(std::floor(std::log10(magnitude))) - int(std::floor(std::log10(step)));
        return tidy_exponent_form(value, std::clamp(digits, 0, 6));
    }
    int decimals = std::clamp(-int(std::floor(std::log10(step) + 1e-9)), 0, 6);
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
    return buf;
}

std::string format_value(double value) {
    if (value == 0) return "0";
    if (!std::isfinite(value)) return std::isnan(value) ? "nan" : value > 0 ? "inf" : "-inf";
    double magnitude = std::abs(value);
    if (needs_exponent(magnitude)) return tidy_exponent_form(value, 2);
    int decimals = std::clamp(2 - int(std::floor(std::log10(magnitude))), 0, 3);
    char buf[48];
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
    std::string s = buf;
    if (s.find('.') != std::string::npos) {  // "1.50" -> "1.5", "12.0" -> "12"
        while (s.back() == '0') s.pop_back();
        if (s.back() == '.') s.pop_back();
    }
    return s;
}

}  // namespace voltex
