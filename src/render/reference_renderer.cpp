#include "render/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "classify/scalar_fields.h"

namespace voltex {
namespace {

// Texel centres at (i + 1/2) / n, clamped at the edges: the 8 neighbours and weights of t.
struct Trilinear {
    int i0[3], i1[3];
    double c[3];
};

Trilinear trilinear_at(const std::array<uint32_t, 3>& dims, glm::dvec3 t) {
    Trilinear w;
    for (int a = 0; a < 3; ++a) {
        const int n = int(dims[a]);
        double x = std::clamp(t[a] * n - 0.5, 0.0, double(n - 1));
        w.i0[a] = int(std::floor(x));
        w.i1[a] = std::min(w.i0[a] + 1, n - 1);
        w.c[a] = x - w.i0[a];
    }
    return w;
}

template <typename F>
void for_corners(const Trilinear& w, F f) {
    for (int k = 0; k < 8; ++k) {
        int x = (k & 1) ? w.i1[0] : w.i0[0], y = (k & 2) ? w.i1[1] : w.i0[1], z = (k & 4) ? w.i1[2] : w.i0[2];
        double wt = ((k & 1) ? w.c[0] : 1 - w.c[0]) * ((k & 2) ? w.c[1] : 1 - w.c[1]) * ((k & 4) ? w.c[2] : 1 - w.c[2]);
        if (wt != 0) f(uint32_t(x), uint32_t(y), uint32_t(z), wt);
    }
}

struct PreparedBox {
    const ReferenceVolume* v;
    glm::dmat4 world_to_unit;
    glm::dvec3 tex_min, tex_max;
    glm::dmat3 normal;  // index-space gradient -> world
};

// Slab test of the ray against the unit cube in the box's own coordinates.
bool intersect_unit_cube(glm::dvec3 o, glm::dvec3 d, double& t0, double& t1) {
    t0 = -std::numeric_limits<double>::infinity();
    t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-300) {
            if (o[a] < 0 || o[a] > 1) return false;
            continue;
        }
        double ta = (0 - o[a]) / d[a], tb = (1 - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0;
}

// The shader's shading (shaders/slice.frag, shade()) in double precision: `g_raw` is the
// gradient in widths of the value range per voxel, `rgb` premultiplied.
glm::dvec3 shade(glm::dvec3 rgb, double alpha, glm::dvec3 g_raw, const glm::dmat3& normal, glm::dvec3 to_eye,
                 const Shading& s) {
    const double len = glm::length(g_raw);
    const double fade = std::min(1.0, len / kFullShadeGradient);
    const glm::dvec3 flat = rgb * double(s.ambient + s.diffuse);
    if (fade < 1e-4) return flat;
    glm::dvec3 n = glm::normalize(normal * g_raw);
    double d = std::abs(glm::dot(n, to_eye));
    glm::dvec3 lit = rgb * (double(s.ambient) + double(s.diffuse) * d) + double(s.specular) * std::pow(d, double(s.shininess)) * alpha;
    return flat + fade * (lit - flat);
}

// The colour a projected value shows (shaders/resolve.frag), `value` in data units.
// The texture holds values within the window only, so the value is clamped to it first.
glm::dvec3 projected_colour(const ReferenceVolume& v, double value, const std::optional<WindowLevel>& wl) {
    const double clamped = std::clamp(value, v.window.lo, v.window.hi);
    if (wl) return glm::dvec3(std::clamp((clamped - (wl->centre - wl->width / 2)) / wl->width, 0.0, 1.0));
    Rgba c = evaluate_at(*v.tf, clamped, v.range);
    return {c.r, c.g, c.b};
}

}  // namespace

glm::dvec4 sample_trilinear(const RgbaVolume& v, glm::dvec3 t) {
    glm::dvec4 out(0.0);
    for_corners(trilinear_at(v.dims, t), [&](uint32_t x, uint32_t y, uint32_t z, double w) {
        const uint8_t* p = v.texel(x, y, z);
        out += w * glm::dvec4(p[0], p[1], p[2], p[3]) / 255.0;
    });
    return out;
}

double sample_trilinear(const Volume& v, glm::dvec3 t) {
    double out = 0;
    for_corners(trilinear_at(v.dims, t), [&](uint32_t x, uint32_t y, uint32_t z, double w) { out += w * v.at(x, y, z); });
    return out;
}

ReferenceImage render_reference(const std::vector<ReferenceVolume>& volumes, const Camera& cam,
                                const ReferenceSettings& settings, WorkerPool& pool) {
    ReferenceImage img;
    img.width = cam.width;
    img.height = cam.height;
    img.rgb.assign(std::size_t(cam.width) * cam.height * 3, 0.0);
    std::vector<PreparedBox> prepared;
    for (const auto& v : volumes) {
        PreparedBox b{&v, glm::inverse(v.box.unit_to_world), glm::dvec3(v.box.tex_min), glm::dvec3(v.box.tex_max),
                      glm::dmat3(1.0)};
        if (v.scalars) {
            const auto& d = v.scalars->dims;
            b.normal = glm::transpose(glm::inverse(glm::dmat3(v.box.unit_to_world))) *
                       glm::dmat3(glm::dvec3(d[0], 0, 0), glm::dvec3(0, d[1], 0), glm::dvec3(0, 0, d[2]));
        }
        prepared.push_back(b);
    }
    const double step = settings.step, exponent = step / settings.delta0;
    const double eye_d = glm::dot(cam.forward, cam.eye);
    const BlendMode blend = settings.blend;

    pool.parallel_for(cam.height, 1, [&](std::size_t row_begin, std::size_t row_end) {
        for (std::size_t py = row_begin; py < row_end; ++py)
            for (uint32_t px = 0; px < cam.width; ++px) {
                Ray ray = pixel_ray(cam, px, uint32_t(py));
                // The GPU draws only planes beyond the near plane; start there too.
                double cos_theta = glm::dot(ray.dir, cam.forward);
                double t_near = (eye_d + cam.near_plane - glm::dot(cam.forward, ray.origin)) / cos_theta;
                double lo = std::numeric_limits<double>::max(), hi = -lo;
                for (const auto& b : prepared) {
                    glm::dvec3 o(b.world_to_unit * glm::dvec4(ray.origin, 1.0));
                    glm::dvec3 d(b.world_to_unit * glm::dvec4(ray.dir, 0.0));
                    double t0, t1;
                    if (intersect_unit_cube(o, d, t0, t1)) {
                        lo = std::min(lo, t0);
                        hi = std::max(hi, t1);
                    }
                }
                lo = std::max(lo, t_near);
                if (settings.section) {
                    // The scalar where the ray meets the plane, shown as a projection shows it.
                    double* out = &img.rgb[3 * (py * cam.width + px)];
                    glm::dvec3 c = settings.background;
                    const glm::dvec3 n(*settings.section);
                    const double along = glm::dot(n, ray.dir);
                    const double t = along != 0 ? -(glm::dot(n, ray.origin) + settings.section->w) / along : -1;
                    const glm::dvec3 p = ray.origin + t * ray.dir;
                    if (t > 0 && t >= t_near && inside_clip_planes(settings.clip_planes, p))
                        for (const auto& b : prepared) {
                            const glm::dvec3 u(b.world_to_unit * glm::dvec4(p, 1.0));
                            if (u.x < 0 || u.y < 0 || u.z < 0 || u.x > 1 || u.y > 1 || u.z > 1 || !b.v->scalars) continue;
                            const glm::dvec3 tex = b.tex_min + u * (b.tex_max - b.tex_min);
                            c = projected_colour(*b.v, sample_trilinear(*b.v->scalars, tex), settings.window_level);
                            break;
                        }
                    for (int k = 0; k < 3; ++k) out[k] = c[k];
                    continue;
                }
                // Caps: the nearest point where the ray meets a clip plane inside a scalar
                // volume and every other plane; the march stops there and the section's
                // colour goes under what lies in front.
                double t_cap = INFINITY;
                glm::dvec3 cap_rgb(0.0);
                if (settings.cap_clip_planes && blend == BlendMode::Composite)
                    for (std::size_t i = 0; i < settings.clip_planes.size(); ++i) {
                        const ClipPlane& plane = settings.clip_planes[i];
                        const double along = glm::dot(glm::dvec3(plane), ray.dir);
                        if (along == 0) continue;
                        const double t = -(glm::dot(glm::dvec3(plane), ray.origin) + plane.w) / along;
                        if (!(t > 0 && t >= t_near && t < t_cap)) continue;
                        const glm::dvec3 p = ray.origin + t * ray.dir;
                        bool inside = true;
                        for (std::size_t j = 0; j < settings.clip_planes.size(); ++j)
                            if (j != i) inside &= inside_clip_plane(settings.clip_planes[j], p);
                        if (!inside) continue;
                        for (const auto& b : prepared) {
                            const glm::dvec3 u(b.world_to_unit * glm::dvec4(p, 1.0));
                            if (u.x < 0 || u.y < 0 || u.z < 0 || u.x > 1 || u.y > 1 || u.z > 1 || !b.v->scalars ||
                                b.v->rgba)
                                continue;
                            const glm::dvec3 tex = b.tex_min + u * (b.tex_max - b.tex_min);
                            cap_rgb = projected_colour(*b.v, sample_trilinear(*b.v->scalars, tex), settings.window_level);
                            t_cap = t;
                            break;
                        }
                    }
                hi = std::min(hi, t_cap);
                const glm::dvec3 to_eye = cam.orthographic ? -cam.forward : -ray.dir;
                glm::dvec3 color(0.0);
                double alpha = 0.0;
                // Projections: the extreme or the sum of the values met, in data units.
                double proj = blend == BlendMode::MinIp ? INFINITY : blend == BlendMode::Mip ? -INFINITY : 0.0;
                std::size_t met = 0;
                const ReferenceVolume* projected = nullptr;
                for (double t = lo + step / 2; t < hi && alpha < 1.0 - 1e-7; t += step) {
                    glm::dvec3 p = ray.origin + t * ray.dir;
                    if (!inside_clip_planes(settings.clip_planes, p)) continue;
                    for (const auto& b : prepared) {
                        glm::dvec3 u(b.world_to_unit * glm::dvec4(p, 1.0));
                        if (u.x < 0 || u.y < 0 || u.z < 0 || u.x > 1 || u.y > 1 || u.z > 1) continue;
                        const glm::dvec3 tex = b.tex_min + u * (b.tex_max - b.tex_min);
                        const ReferenceVolume& v = *b.v;
                        if (v.rgba) {
                            glm::dvec4 s = sample_trilinear(*v.rgba, tex);
                            if (s.a <= 0) continue;
                            if (v.straight) s = glm::dvec4(glm::dvec3(s) * s.a, s.a);
                            glm::dvec3 rgb = glm::min(glm::dvec3(s), glm::dvec3(s.a));
                            double a = 1.0 - std::pow(1.0 - std::min(s.a, 1.0), exponent);
                            color += (1.0 - alpha) * rgb * (a / s.a);
                            alpha += (1.0 - alpha) * a;
                            continue;
                        }
                        if (v.classify_at_voxels) {
                            glm::dvec4 s(0.0);
                            for_corners(trilinear_at(v.scalars->dims, tex), [&](uint32_t x, uint32_t y, uint32_t z, double w) {
                                Rgba c = evaluate_at(*v.tf, v.scalars->at(x, y, z), v.range);
                                s += w * glm::dvec4(double(c.r) * c.a, double(c.g) * c.a, double(c.b) * c.a, c.a);
                            });
                            if (s.a <= 0) continue;
                            double a = 1.0 - std::pow(1.0 - std::min(s.a, 1.0), exponent);
                            color += (1.0 - alpha) * glm::dvec3(s) * (a / s.a);
                            alpha += (1.0 - alpha) * a;
                            continue;
                        }
                        const double value = sample_trilinear(*v.scalars, tex);
                        if (blend != BlendMode::Composite) {
                            projected = &v;
                            ++met;
                            if (blend == BlendMode::Mip) proj = std::max(proj, value);
                            else if (blend == BlendMode::MinIp) proj = std::min(proj, value);
                            else proj += std::clamp(value, v.window.lo, v.window.hi);
                            continue;
                        }
                        Rgba c = evaluate_at(*v.tf, value, v.range);
                        if (c.a <= 0) continue;
                        double a = 1.0 - std::pow(1.0 - std::min(double(c.a), 1.0), exponent);
                        glm::dvec3 rgb = glm::dvec3(c.r, c.g, c.b) * a;
                        if (settings.shading.enabled) {
                            glm::dvec3 g;
                            const auto& d = v.scalars->dims;
                            for (int k = 0; k < 3; ++k) {
                                glm::dvec3 e(0.0);
                                e[k] = 1.0 / d[k];
                                g[k] = (sample_trilinear(*v.scalars, tex + e) - sample_trilinear(*v.scalars, tex - e)) /
                                       (2.0 * range_width(v.range));
                            }
                            rgb = shade(rgb, a, g, b.normal, to_eye, settings.shading);
                        }
                        color += (1.0 - alpha) * rgb;
                        alpha += (1.0 - alpha) * a;
                    }
                }
                double* out = &img.rgb[3 * (py * cam.width + px)];
                if (blend != BlendMode::Composite) {
                    glm::dvec3 c = settings.background;
                    if (met > 0) c = projected_colour(*projected, blend == BlendMode::Average ? proj / double(met) : proj,
                                                      settings.window_level);
                    for (int k = 0; k < 3; ++k) out[k] = c[k];
                    continue;
                }
                if (t_cap < INFINITY) {
                    color += (1.0 - alpha) * cap_rgb;
                    alpha = 1.0;
                }
                color += (1.0 - alpha) * settings.background;
                for (int c = 0; c < 3; ++c) out[c] = color[c];
            }
    });
    return img;
}

}  // namespace voltex
