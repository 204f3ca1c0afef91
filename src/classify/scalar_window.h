// The scalar window: which data values a scalar texture spans (texture 0 and 1), and which
// values a transfer function can show.
//
// The window rule (docs/architecture.md, "Scalar window"): a 16-bit encoding (r16) spans
// the volume's whole value range. An 8-bit one (r8, bc4, bc3-gradient) spans the TF's
// visible support (the values with opacity > 0) widened by six times its width on each
// side, clamped to the data: the whole range unless the TF looks at less than about a
// thirteenth of it, and then a 12-bit CT keeps 13x the precision where the TF looks. Values
// outside the window clamp to its ends, where the TF is transparent; the margin keeps the
// values a clamped neighbour is interpolated with away from the support, so a surface it
// borders moves little (at most 1/7 of a voxel for a clamped value next to one at the far
// end of the support).
#pragma once
#include <optional>

#include "classify/transfer_function.h"
#include "volume/volume.h"

namespace voltex {

struct ScalarWindow {
    double lo = 0, hi = 1;  // data values at texture value 0 and 1; hi > lo
    bool operator==(const ScalarWindow&) const = default;
    double width() const { return hi - lo; }
    // Texture value of a data value, clamped to [0, 1].
    double to_unit(double v) const;
    double from_unit(double t) const { return lo + t * (hi - lo); }
};

struct ValueInterval {
    double lo = 0, hi = 0;
};

// The TF at data value v (a normalized TF spans `data`).
Rgba evaluate_at(const TransferFunction& tf, double v, ValueRange data);

// The smallest interval of data values, within `data`, outside which the TF's opacity is 0
// everywhere; std::nullopt if it is 0 over all of `data`.
std::optional<ValueInterval> visible_support(const TransferFunction& tf, ValueRange data);

// Whether any value in [v0, v1] has opacity > 0 (for skipping empty bricks).
bool any_visible(const TransferFunction& tf, ValueRange data, double v0, double v1);

// The window rule above, for a texture of `bits` (8 or 16) per scalar.
ScalarWindow scalar_window(const TransferFunction& tf, ValueRange data, int bits);

// Whether textures encoded over `w` show `tf` as they should: the TF is transparent outside
// the window, so the clamp changes nothing it shows. A TF edit that fails this re-encodes.
bool window_fits(const ScalarWindow& w, const TransferFunction& tf, ValueRange data);

// One line for --stats and the viewer: "window -1024 .. 3071 (the data range)".
std::string window_text(const ScalarWindow& w, ValueRange data);

}  // namespace voltex
