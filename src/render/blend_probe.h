// How the device rounds half-float blending, found by a probe once per device, and the
// render-target precision `--framebuffer auto` picks from it.
//
// The probe blends one premultiplied colour 64 times with "over" into a 4x4 RGBA16F target
// and compares the result with the same sums in double precision rounded to half floats
// after each blend, to nearest and toward zero. Lavapipe (Mesa 22.3) rounds toward zero:
// at spacing 0.25 the analytic cube came out at 152/255 for 158.3.
#pragma once
#include <string>

#include "gpu/vulkan_context.h"
#include "render/render_target.h"

namespace voltex {

enum class HalfBlendRounding { Nearest, TowardZero, Other };
const char* rounding_name(HalfBlendRounding r);  // "to nearest", "toward zero", "other"

// Runs the probe the first time for this device (a few milliseconds), then remembers it.
HalfBlendRounding probe_half_blend_rounding(VulkanContext& ctx);

// Above this many slices a sum of contributions stalls even in half floats that round to
// nearest (10,000 contributions of about 1e-4 stop at 0.125-0.25: tests/test_stability.cpp).
constexpr double kMaxHalfFloatSlices = 1024;

struct FramebufferChoice {
    FramebufferFormat format;
    std::string reason;  // one line for --stats and the viewer
};

// RGBA16F where the device rounds half-float blends to nearest and about `slices` slices
// keep the sums exact enough; RGBA32F otherwise (where it blends; else RGBA16F, said so).
FramebufferChoice choose_framebuffer(VulkanContext& ctx, double slices);

}  // namespace voltex
