#version 450
// The background, opaque, blended under the front-to-back picture (src ONE_MINUS_DST_ALPHA,
// dst ONE): colour + (1 - alpha) * background, alpha 1, as "over" onto a cleared background.
layout(push_constant) uniform Push {
    vec4 background;
} pc;
layout(location = 0) out vec4 out_color;

void main() { out_color = vec4(pc.background.rgb, 1.0); }
