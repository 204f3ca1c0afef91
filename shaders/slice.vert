#version 450
// View-aligned proxy slice: world-space vertices with their 3D texture coordinates, and the
// texture offset of half a slab along the viewing ray (pre-integration's front and back
// samples; an affine function of the position on the plane, so it interpolates exactly).

layout(location = 0) in vec3 in_pos;
layout(location = 1) in vec3 in_tex;
layout(location = 2) in vec3 in_half_slab;
layout(location = 3) in vec3 in_box_lo;  // pre-integration: the box each slab is cut to
layout(location = 4) in vec3 in_box_hi;
layout(location = 5) in vec3 in_own_lo;  // the fragments this polygon draws (slice_geometry.h)
layout(location = 6) in vec3 in_own_hi;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 eye_exponent;    // xyz: eye (world); w: slice step / Δ0 along the view axis
    vec4 forward_ortho;   // xyz: view direction; w: 1 for orthographic projection
    vec4 texel;           // xyz: one texel of the brick's image in texture coordinates; w: half a slice (world, along the view axis)
    vec4 window;         // caps: window low, 1 / width (texture units), z: 1 = grayscale
} pc;

layout(location = 0) out vec3 out_tex;
layout(location = 1) out vec3 out_world;
layout(location = 2) out vec3 out_half_slab;
layout(location = 3) flat out vec3 out_box_lo;
layout(location = 4) flat out vec3 out_box_hi;
layout(location = 5) flat out vec3 out_own_lo;
layout(location = 6) flat out vec3 out_own_hi;

void main() {
    out_tex = in_tex;
    out_world = in_pos;
    out_half_slab = in_half_slab;
    out_box_lo = in_box_lo;
    out_box_hi = in_box_hi;
    out_own_lo = in_own_lo;
    out_own_hi = in_own_hi;
    gl_Position = pc.view_proj * vec4(in_pos, 1.0);
}
