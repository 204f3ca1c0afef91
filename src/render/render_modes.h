// How the renderers combine samples along a ray: blend modes, shading, window/level.
// Shared by the GPU slice renderer, the CPU reference renderer and the scene format.
#pragma once
#include <optional>
#include <string>

namespace voltex {

// composite: emission-absorption, front to back or back to front ("over").
// mip / minip: the largest / smallest scalar along the ray, then the TF or a window/level.
// average: the mean scalar along the ray (inside the volume), then the same.
// All but composite need a scalar encoding.
enum class BlendMode { Composite, Mip, MinIp, Average };
const char* blend_name(BlendMode b);  // "composite", "mip", "minip", "average"
std::optional<BlendMode> parse_blend(const std::string& s);

// Blinn-Phong with a headlight: colour * (ambient + diffuse |n.l|) + specular |n.h|^shininess,
// faded out where the gradient is small (classify/scalar_fields.h).
struct Shading {
    bool enabled = false;
    float ambient = 0.3f, diffuse = 0.7f, specular = 0.25f, shininess = 24.0f;
    bool operator==(const Shading&) const = default;
};

// Grayscale display of a projected scalar: data values centre -+ width/2 map to black..white.
struct WindowLevel {
    double centre = 0, width = 1;
    bool operator==(const WindowLevel&) const = default;
};

}  // namespace voltex
