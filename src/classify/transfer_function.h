// Transfer functions: piecewise-linear colour and opacity over the scalar value
// (docs/architecture.md, section 4). Opacity is per unit distance of one voxel of the finest volume in
// the scene (Δ0); the renderer corrects it for the real slice spacing.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace voltex {

struct TransferFunction {
    enum class Space { Data, Normalized };  // x in data units, or in [0, 1] of the value range
    Space space = Space::Normalized;
    std::vector<std::array<float, 4>> color;    // {x, r, g, b}, x ascending, rgb in [0, 1]
    std::vector<std::array<float, 2>> opacity;  // {x, a}, x ascending, a in [0, 1]
    std::string name;                           // preset name or file path, for messages
};

struct Rgba {
    float r, g, b, a;  // straight (not premultiplied) colour
};

// Value of the TF at x (in the TF's own space); clamped to the end points outside them.
Rgba evaluate(const TransferFunction& tf, float x);

// Parses the JSON text; `source` names it in error messages. Throws voltex::Error.
TransferFunction parse_transfer_function(const std::string& json_text, const std::string& source);

// A preset name (assets/tf: ct-bone, ct-soft-tissue, ct-angio, ct-lung, mri-brain, mr-default,
// mr-angio, grayscale) or a JSON file path.
TransferFunction load_transfer_function(const std::string& name_or_path);

std::vector<std::string> preset_names();
std::string transfer_function_to_json(const TransferFunction& tf);

}  // namespace voltex
