#version 450
// One sample of the classified volume per slice, opacity-corrected for the distance the
// viewing ray travels between two slices (DESIGN.md section 4), output premultiplied for
// fixed-function "over" blending (src ONE, dst ONE_MINUS_SRC_ALPHA).

layout(set = 0, binding = 0) uniform sampler3D volume;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 eye_exponent;
    vec4 forward_ortho;
} pc;

layout(location = 0) in vec3 in_tex;
layout(location = 1) in vec3 in_world;
layout(location = 0) out vec4 out_color;

void main() {
    vec4 s = texture(volume, in_tex);
    if (s.a <= 0.0) discard;
    // BC3 quantises colour and alpha apart, so decoded rgb can exceed alpha.
    s.rgb = min(s.rgb, vec3(s.a));
    // Planes are step apart along the view axis; an oblique perspective ray crosses a
    // longer stretch between them: step / cos(theta).
    float cos_theta = pc.forward_ortho.w > 0.5
        ? 1.0
        : max(dot(normalize(in_world - pc.eye_exponent.xyz), pc.forward_ortho.xyz), 1e-3);
    float exponent = pc.eye_exponent.w / cos_theta;
    float a = 1.0 - pow(max(1.0 - s.a, 0.0), exponent);
    out_color = vec4(s.rgb * (a / s.a), a);
}
