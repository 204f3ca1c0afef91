#version 450
// One constant colour: the blend-rounding probe (render/blend_probe.cpp) blends it many times.
layout(push_constant) uniform Push { vec4 colour; } pc;
layout(location = 0) out vec4 out_color;
void main() { out_color = pc.colour; }
