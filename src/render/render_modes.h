// How the renderers combine samples along a ray: blend modes, shading, window/level.
// Shared by the GPU slice renderer, the CPU reference renderer and the scene format.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace voltex {

// composite: emission-absorption, front to back or back to front ("over").
// mip / minip: the largest / smallest scalar along the ray, then the TF or a window/level.
// average: the mean scalar along the ray (inside the volume), then the same.
// All but composite need a scalar encoding.
enum class BlendMode { Composite, Mip, MinIp, Average };
const char* blend_name(BlendMode b);  // "composite", "mip", "minip", "average"
std::optional<BlendMode> parse_blend(const std::string& s);

// The order slices composite in. Front to back blends each slice *under* what is there
// (src ONE_MINUS_DST_ALPHA, dst ONE) and lets a ray stop once it is opaque: a stencil mask,
// refreshed every `every` slices, stops shading where the accumulated opacity has reached
// 1 - eps (what is behind can change such a pixel by at most eps). Back to front blends
// "over" and shades every slice: kept for comparison. Only composite blending has an order.
struct Compositing {
    bool front_to_back = true;
    double eps = 1.0 / 256;  // 0: no early termination (front to back still)
    uint32_t every = 32;     // slices between mask refreshes
    bool operator==(const Compositing&) const = default;
};
// Whether a frame composites front to back behind the termination mask: composite blending,
// not a section view (drawn as a projection), and the order asks for it.
inline bool uses_termination_mask(BlendMode blend, bool section, const Compositing& c) {
    return blend == BlendMode::Composite && !section && c.front_to_back;
}

// Most steps of the spacing one slice may stand for (RenderModes::steps_per_slice).
inline constexpr uint32_t kMaxStepsPerSlice = 16;

// Steps a slice stands for: `asked` where it is given (> 0), else what measured fastest at the
// spacing (docs/benchmarks.md, "Steps a slice"): more steps a slice mean fewer planes for the
// rasteriser and the blend unit, but slabs that reach further past the occupied cells. On the
// MRI brain and the CT head spike, 8 steps were fastest at spacing 0.5 (12 was within 4%),
// 6 at spacings 1 and 2 (6-13% faster than 8), 4 at spacing 4.
inline uint32_t steps_per_slice_at(uint32_t asked, double spacing) {
    if (asked > 0) return asked;
    return spacing < 0.75 ? 8 : spacing < 3 ? 6 : 4;
}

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

// A world-space clip plane (a, b, c, d): what has a*x + b*y + c*z + d >= 0 is kept. Applied
// to the proxy slices (polygons are clipped, no fragment is discarded) and to the reference.
using ClipPlane = glm::dvec4;
inline constexpr std::size_t kMaxClipPlanes = 6;

// A section view: the scalars on one plane, opaque, through the TF's colour or a
// window/level (as a projection shows them). Named sections are planes normal to a world
// axis through the scene's centre, moved by `offset` along it: sagittal (x), coronal (y),
// axial (z); `plane` is an explicit one (n.p + d = 0, n unit length).
struct SectionSpec {
    int axis = -1;                    // 0, 1, 2; -1: `plane`
    double offset = 0;                // world units along the axis
    ClipPlane plane{0.0, 0.0, 1.0, 0.0};
};
// The plane of `s` for a scene centred at `centre`.
inline ClipPlane section_plane(const SectionSpec& s, const glm::dvec3& centre) {
    if (s.axis < 0) return s.plane;
    ClipPlane p(0.0);
    p[s.axis] = 1.0;
    p.w = -(centre[s.axis] + s.offset);
    return p;
}

// Whether `p` lies on the kept side of one plane.
inline bool inside_clip_plane(const ClipPlane& c, const glm::dvec3& p) {
    return !(c.x * p.x + c.y * p.y + c.z * p.z + c.w < 0);
}

// Whether `p` lies on the kept side of every plane.
inline bool inside_clip_planes(const std::vector<ClipPlane>& planes, const glm::dvec3& p) {
    for (const ClipPlane& c : planes)
        if (!inside_clip_plane(c, p)) return false;
    return true;
}

}  // namespace voltex
