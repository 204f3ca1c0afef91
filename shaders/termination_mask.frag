#version 450
// Early ray termination: survives (and so sets the stencil bit) where the front-to-back
// accumulation's alpha has reached the threshold; later slices skip those pixels.
layout(set = 0, binding = 0) uniform sampler2D accumulated;
layout(push_constant) uniform Push {
    vec4 threshold;  // x
} pc;

void main() {
    if (texelFetch(accumulated, ivec2(gl_FragCoord.xy), 0).a < pc.threshold.x) discard;
}
