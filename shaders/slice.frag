#version 450
// One slab of the volume per slice, for fixed-function "over" blending (src ONE, dst
// ONE_MINUS_SRC_ALPHA) of premultiplied colour, or one scalar for the projection blend
// modes. Which path runs is fixed per pipeline by specialization constants.
//
// Opacity is per unit distance Δ0 (docs/architecture.md, "Transfer functions"); a slab is
// the distance between two slices along the viewing ray, step / cos(theta) for an oblique
// perspective ray, so alpha = 1 - (1 - a)^(step / Δ0 / cos(theta)).

// 0: premultiplied RGBA (rgba8); 1: straight RGBA (bc3); 2: scalar in R (r8, r16, bc4);
// 3: gradient in RGB, scalar in A (bc3-gradient).
layout(constant_id = 0) const int SOURCE = 0;
// Scalar sources: pre-integrated slabs from the 2-D table instead of the 1-D TF table.
layout(constant_id = 1) const bool PREINTEGRATED = false;
// 0: none; 1: the stored gradient (SOURCE 3); 2: central differences of the scalar.
layout(constant_id = 2) const int SHADING = 0;
// 0: composite; 1: maximum (MIP); 2: maximum of 1 - s (MinIP); 3: sum and count (average);
// 4: a cap, blended as composite: the scalar on a clip plane through the TF's colour (or the
// window's grayscale), opaque.
layout(constant_id = 3) const int BLEND = 0;
// Pre-integrated: the slabs of one step each that a slice stands for. Its slab (from half a
// slice nearer to half a slice further) is cut into STEPS slabs between STEPS + 1 samples,
// composited here front to back: neighbouring slabs share their end sample, and the
// rasteriser and the blend unit work once per STEPS steps (render/renderer.h).
layout(constant_id = 4) const int STEPS = 1;
// Composite: each slice stands for the slab from half a slice nearer to half a slice further,
// cut to its box and into STEPS slabs of one step; without pre-integration each of them is
// the sample at its middle. Off: one sample at the slice, a whole step (sections, projections).
layout(constant_id = 5) const bool SLABS = false;
// Composite with slabs: the clip planes that cut them (frame.clip_planes[0 .. CLIPS - 1]). A
// constant, not the uniform count: a loop bounded by a uniform doubled llvmpipe's frame time
// (MRI brain bc4 231 -> 434 ms) even with no plane.
layout(constant_id = 6) const int CLIPS = 0;

layout(set = 0, binding = 0) uniform sampler3D volume;
layout(set = 0, binding = 1) uniform sampler1D tf_table;
layout(set = 0, binding = 2) uniform sampler2D preint_table;
layout(set = 0, binding = 3) uniform VolumeUniforms {
    mat4 normal_matrix;  // columns 0-2: index-space gradient -> world
    vec4 shading;        // ambient, diffuse, specular, shininess
    vec4 tables;         // 1-D table size, 2-D table size, step / Δ0 of the 2-D table, fade per gradient length
} vol;

// The clip planes (render/slice_pipelines.h, SliceFrameUniforms): world points with
// n.p + d >= 0 are kept.
layout(set = 0, binding = 4) uniform FrameUniforms {
    vec4 clip_planes[6];
} frame;

layout(push_constant) uniform Push {
    mat4 view_proj;
    vec4 eye_exponent;
    vec4 forward_ortho;
    vec4 texel;          // xyz: one texel of the brick's image (texture units); w: half a slice (world, view axis)
    vec4 window;         // caps: window low, 1 / width (texture units), z: 1 = grayscale
} pc;

layout(location = 0) in vec3 in_tex;
layout(location = 1) in vec3 in_world;
layout(location = 2) in vec3 in_half_slab;
layout(location = 3) flat in vec3 in_box_lo;
layout(location = 4) flat in vec3 in_box_hi;
layout(location = 5) flat in vec3 in_own_lo;
layout(location = 6) flat in vec3 in_own_hi;
layout(location = 0) out vec4 out_color;

// bc3-gradient's stored zero (classify/scalar_fields.h): RGB565 holds these bytes exactly.
const vec3 kGradientZero = vec3(132.0, 130.0, 132.0) / 255.0;

float scalar_at(vec3 t) { return SOURCE == 3 ? texture(volume, t).a : texture(volume, t).r; }

// Opacity a of a unit path (Δ0, or the 2-D table's step) over a path `exponent` times as long.
float corrected(float a, float exponent) { return 1.0 - pow(max(1.0 - a, 0.0), exponent); }

// Table coordinate of a value in [0, 1]: entry centres at (i + 0.5) / n.
float table_coord(float v, float n) { return (v * (n - 1.0) + 0.5) / n; }

// Blinn-Phong with a headlight (the light is at the eye, so the half vector is the view
// direction), faded in by the gradient's length so noise in homogeneous regions stays
// unshaded. `g`: the gradient in index space (stored or texture units: vol.tables.w scales
// its length to the fade).
vec3 shade(vec3 rgb, float alpha, vec3 g, vec3 to_eye) {
    float fade = min(length(g) * vol.tables.w, 1.0);
    vec3 flat_rgb = rgb * (vol.shading.x + vol.shading.y);
    if (fade < 1e-4) return flat_rgb;
    vec3 n = normalize(mat3(vol.normal_matrix) * g);
    float d = abs(dot(n, to_eye));  // two-sided: a gradient points into the denser side
    vec3 lit = rgb * (vol.shading.x + vol.shading.y * d) + vol.shading.z * pow(d, vol.shading.w) * alpha;
    return mix(flat_rgb, lit, fade);
}

vec3 computed_gradient(vec3 t) {
    vec3 e = pc.texel.xyz;
    vec3 g = 0.5 * vec3(scalar_at(t + vec3(e.x, 0, 0)) - scalar_at(t - vec3(e.x, 0, 0)),
                        scalar_at(t + vec3(0, e.y, 0)) - scalar_at(t - vec3(0, e.y, 0)),
                        scalar_at(t + vec3(0, 0, e.z)) - scalar_at(t - vec3(0, 0, e.z)));
    return g;
}

// One pre-integrated slab of one step between the texels f (nearer) and b, premultiplied and
// opacity-corrected for a path `k` times the table's; shaded at its centre (texture
// coordinate `centre`).
vec4 preintegrated_slab(vec4 f, vec4 b, vec3 centre, vec3 to_eye, float k) {
    float front = SOURCE == 3 ? f.a : f.r, back = SOURCE == 3 ? b.a : b.r;
    float n = vol.tables.y;
    // Straight colour and log2 transmittance of a slab of the table's step
    // (classify/tf_tables.h, preintegration_texels); a longer path (oblique ray, or a table
    // of another spacing) scales the optical depth.
    vec4 slab = texture(preint_table, vec2(table_coord(front, n), table_coord(back, n)));
    if (slab.a >= 0.0) return vec4(0.0);
    float a = 1.0 - exp2(slab.a * k);
    vec4 c = vec4(slab.rgb * a, a);
    // The stored gradient: the mean of the slab's two ends.
    if (SHADING == 1) c.rgb = shade(c.rgb, c.a, (0.5 * (f.rgb + b.rgb) - kGradientZero) * (255.0 / 127.0), to_eye);
    if (SHADING == 2) c.rgb = shade(c.rgb, c.a, computed_gradient(centre), to_eye);
    return c;
}

// One sample's share of a ray that is not pre-integrated, premultiplied and opacity-corrected
// for `exponent` (its length over Δ0); shaded at the sample.
vec4 point_sample(vec3 t, vec3 to_eye, float exponent) {
    vec4 s = texture(volume, t);
    if (SOURCE == 0 || SOURCE == 1) {
        if (s.a <= 0.0) return vec4(0.0);
        float a = corrected(s.a, exponent);
        // Premultiplied: filtering bytes keeps rgb <= a; the clamp guards the rounding.
        // Straight: the colour is premultiplied after filtering.
        return SOURCE == 0 ? vec4(min(s.rgb, vec3(s.a)) * (a / s.a), a) : vec4(s.rgb * a, a);
    }
    float v = SOURCE == 3 ? s.a : s.r;
    vec4 tv = texture(tf_table, table_coord(v, vol.tables.x));
    if (tv.a <= 0.0) return vec4(0.0);
    float a = corrected(tv.a, exponent);
    vec4 c = vec4(tv.rgb * a, a);
    if (SHADING == 1) c.rgb = shade(c.rgb, c.a, (s.rgb - kGradientZero) * (255.0 / 127.0), to_eye);
    if (SHADING == 2) c.rgb = shade(c.rgb, c.a, computed_gradient(t), to_eye);
    return c;
}

void main() {
    // Boxes overlap a little where they meet; each fragment is drawn by the one box that owns
    // its texture coordinate (half-open, so exactly one of two neighbours), not by whichever
    // polygon the rasteriser happened to give it.
    if (BLEND != 4 && (any(lessThan(in_tex, in_own_lo)) || any(greaterThanEqual(in_tex, in_own_hi)))) discard;
    if (BLEND == 4) {
        // What a section view shows at this point (resolve.frag's TF path), as a surface.
        vec4 s = texture(volume, in_tex);
        float v = SOURCE == 3 ? s.a : s.r;
        vec3 rgb = pc.window.z > 0.5 ? vec3(clamp((v - pc.window.x) * pc.window.y, 0.0, 1.0))
                                     : texture(tf_table, table_coord(v, vol.tables.x)).rgb;
        out_color = vec4(rgb, 1.0);
        return;
    }
    if (BLEND != 0) {
        vec4 s = texture(volume, in_tex);
        float v = SOURCE == 3 ? s.a : s.r;
        out_color = vec4(BLEND == 2 ? 1.0 - v : v, 1.0, 0.0, 0.0);
        return;
    }
    bool ortho = pc.forward_ortho.w > 0.5;
    vec3 to_eye = ortho ? -pc.forward_ortho.xyz : normalize(pc.eye_exponent.xyz - in_world);
    float cos_theta = ortho ? 1.0 : max(dot(-to_eye, pc.forward_ortho.xyz), 1e-3);
    float exponent = pc.eye_exponent.w / cos_theta;

    if (!SLABS) {
        vec4 c = point_sample(in_tex, to_eye, exponent);
        if (c.a <= 0.0) discard;
        out_color = c;
        return;
    }
    // The slice's slab is in_tex + u in_half_slab, u in [-1, 1] (the nearer end at -1), cut
    // to the part [u0, u1] inside the box: neighbouring boxes' slabs meet at their faces,
    // and none passes a face of the volume.
    vec3 h = mix(vec3(1e-30), in_half_slab, greaterThan(abs(in_half_slab), vec3(1e-30)));
    vec3 ua = (in_box_lo - in_tex) / h, ub = (in_box_hi - in_tex) / h;
    vec3 un = min(ua, ub), uf = max(ua, ub);
    float u0 = max(-1.0, max(un.x, max(un.y, un.z))), u1 = min(1.0, min(uf.x, min(uf.y, uf.z)));
    // The slab in world space, in_world + u w: a perspective ray starts at the eye, so the
    // slab of a plane nearer than half a slice starts there too (the eye inside a volume).
    vec3 w = pc.forward_ortho.xyz * pc.texel.w;
    if (!ortho) {
        float depth = dot(in_world - pc.eye_exponent.xyz, pc.forward_ortho.xyz);
        w = (in_world - pc.eye_exponent.xyz) * (pc.texel.w / depth);
        u0 = max(u0, -depth / pc.texel.w);
    }
    // The clip planes cut the slab where they cut the ray (the polygon is cut already).
    for (int i = 0; i < CLIPS; ++i) {
        float c0 = dot(frame.clip_planes[i].xyz, in_world) + frame.clip_planes[i].w;
        float c1 = dot(frame.clip_planes[i].xyz, w);
        if (c1 > 0.0) u0 = max(u0, -c0 / c1);
        else if (c1 < 0.0) u1 = min(u1, -c0 / c1);
    }
    if (u0 >= u1) discard;
    // STEPS slabs of one step, their ends at u = 2i / STEPS - 1 kept within [u0, u1]; a slab
    // cut short keeps its optical depth per length (its share of a whole step).
    vec4 c = vec4(0.0);
    float e0 = clamp(-1.0, u0, u1);
    if (PREINTEGRATED) {
        // The path of a whole step over the table's (which holds slabs of its own step).
        const float per_step = exponent / vol.tables.z;
        vec4 f = texture(volume, in_tex + in_half_slab * e0);
        for (int i = 1; i <= STEPS; ++i) {
            float e1 = clamp(float(2 * i - STEPS) / float(STEPS), u0, u1);
            vec4 b = texture(volume, in_tex + in_half_slab * e1);
            float share = (e1 - e0) * (0.5 * float(STEPS));
            if (share > 0.0)
                c += (1.0 - c.a) * preintegrated_slab(f, b, in_tex + in_half_slab * (0.5 * (e0 + e1)), to_eye,
                                                      per_step * share);
            f = b;
            e0 = e1;
        }
    } else {
        // The sample in the middle of each (midpoint rule): one step a slab, as if every
        // step were a slice of its own, composited here instead of in the blend unit.
        for (int i = 1; i <= STEPS; ++i) {
            float e1 = clamp(float(2 * i - STEPS) / float(STEPS), u0, u1);
            float share = (e1 - e0) * (0.5 * float(STEPS));
            if (share > 0.0)
                c += (1.0 - c.a) * point_sample(in_tex + in_half_slab * (0.5 * (e0 + e1)), to_eye, exponent * share);
            e0 = e1;
        }
    }
    if (c.a <= 0.0) discard;
    out_color = c;
}
