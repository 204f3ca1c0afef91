#version 450
// Reads every texel of a 3D texture with texelFetch (no filtering) into a buffer, so tests
// can compare what the GPU decodes with what the CPU decoder produces.
layout(local_size_x = 64) in;
layout(set = 0, binding = 0) uniform sampler3D volume;
layout(set = 0, binding = 1, std430) writeonly buffer Out { vec4 texels[]; };
layout(push_constant) uniform Push { ivec4 dims; } pc;

void main() {
    uint i = gl_GlobalInvocationID.x;
    uint n = uint(pc.dims.x * pc.dims.y * pc.dims.z);
    if (i >= n) return;
    int x = int(i % uint(pc.dims.x));
    int y = int((i / uint(pc.dims.x)) % uint(pc.dims.y));
    int z = int(i / uint(pc.dims.x * pc.dims.y));
    texels[i] = texelFetch(volume, ivec3(x, y, z), 0);
}
