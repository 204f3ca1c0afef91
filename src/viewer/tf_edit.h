// Edits of a transfer function's control points, shared by the ImGui editor and --script.
// Points stay sorted by x (equal x is a step, as the TF format allows) and at least one of
// each kind remains, so every edited TF is one the JSON parser would accept. Positions are
// in the TF's own space (data units, or [0, 1] of the value range for "normalized").
#pragma once
#include <array>
#include <cstddef>

#include "classify/transfer_function.h"
#include "volume/volume.h"

namespace voltex {

// Sets the opacity at exactly x, or inserts a point there. Returns the point's index.
std::size_t set_opacity_point(TransferFunction& tf, float x, float a);
std::size_t set_color_point(TransferFunction& tf, float x, const std::array<float, 3>& rgb);

// Moves a point; x is clamped between its neighbours so the order is kept, a to [0, 1].
void move_opacity_point(TransferFunction& tf, std::size_t i, float x, float a);
void move_color_point(TransferFunction& tf, std::size_t i, float x);

// False (and no change) when it is the last point of its kind.
bool remove_opacity_point(TransferFunction& tf, std::size_t i);
bool remove_color_point(TransferFunction& tf, std::size_t i);

// Window/level over the span of all control points: level is its centre, width its size.
// Setting it maps every point linearly from the old span to the new one, as a CT viewer's
// window/level drag moves and stretches the ramp.
struct TfWindow {
    float level = 0, width = 0;
};
TfWindow tf_window(const TransferFunction& tf);
void set_tf_window(TransferFunction& tf, TfWindow wl);  // width clamped to > 0

// The editor's horizontal axis is the volume's value range in data units, whatever the TF's
// space; these convert between the two.
struct TfAxis {
    ValueRange data;  // the volume's value range (what classify normalises with)
    TransferFunction::Space space = TransferFunction::Space::Normalized;
    float to_data(float tf_x) const;
    float to_tf(float data_x) const;
};

}  // namespace voltex
