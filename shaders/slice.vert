#version 450
// View-aligned proxy slice: world-space vertices with their 3D texture coordinates.

layout(location = 0) in vec3 in_pos;
layout(location = 1) in vec3 in_tex;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 eye_exponent;    // xyz: eye (world); w: slice step / Δ0 along the view axis
    vec4 forward_ortho;   // xyz: view direction; w: 1 for orthographic projection
} pc;

layout(location = 0) out vec3 out_tex;
layout(location = 1) out vec3 out_world;

void main() {
    out_tex = in_tex;
    out_world = in_pos;
    gl_Position = pc.view_proj * vec4(in_pos, 1.0);
}
