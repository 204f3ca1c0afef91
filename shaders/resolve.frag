#version 450
// MIP, MinIP and average: the projected scalar of each pixel (the accumulation target:
// R = maximum, maximum of 1 - s, or sum; G = samples) through the TF's colour or a
// window/level grayscale, opaque where a ray met the volume, the background elsewhere.

layout(set = 0, binding = 0) uniform sampler2D accumulated;
layout(set = 0, binding = 1) uniform sampler1D tf_table;

layout(push_constant) uniform Push {
    vec4 background;   // rgb; a: 1 = MinIP, 2 = average, 0 = MIP
    vec4 window;       // x: window low in texture units, y: 1 / width in texture units, z: 1 = use it
    vec4 tables;       // x: 1-D table size
} pc;

layout(location = 0) out vec4 out_color;

void main() {
    vec2 acc = texelFetch(accumulated, ivec2(gl_FragCoord.xy), 0).rg;
    if (acc.g <= 0.0) {
        out_color = vec4(pc.background.rgb, 1.0);
        return;
    }
    float v = pc.background.a == 1.0 ? 1.0 - acc.r : pc.background.a == 2.0 ? acc.r / acc.g : acc.r;
    vec3 rgb;
    if (pc.window.z > 0.5) {
        rgb = vec3(clamp((v - pc.window.x) * pc.window.y, 0.0, 1.0));
    } else {
        float n = pc.tables.x;
        rgb = texture(tf_table, (v * (n - 1.0) + 0.5) / n).rgb;
    }
    out_color = vec4(rgb, 1.0);
}
