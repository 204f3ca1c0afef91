#include "render/reference_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voltex {

glm::dvec4 sample_trilinear(const RgbaVolume& v, glm::dvec3 t) {
    double c[3];
    int i0[3], i1[3];
    for (int a = 0; a < 3; ++a) {
        const int n = int(v.dims[a]);
        double x = std::clamp(t[a] * n - 0.5, 0.0, double(n - 1));
        i0[a] = int(std::floor(x));
        i1[a] = std::min(i0[a] + 1, n - 1);
        c[a] = x - i0[a];
    }
    glm::dvec4 out(0.0);
    for (int k = 0; k < 8; ++k) {
        int x = (k & 1) ? i1[0] : i0[0], y = (k & 2) ? i1[1] : i0[1], z = (k & 4) ? i1[2] : i0[2];
        double w = ((k & 1) ? c[0] : 1 - c[0]) * ((k & 2) ? c[1] : 1 - c[1]) * ((k & 4) ? c[2] : 1 - c[2]);
        if (w == 0) continue;
        const uint8_t* p = v.texel(uint32_t(x), uint32_t(y), uint32_t(z));
        out += w * glm::dvec4(p[0], p[1], p[2], p[3]) / 255.0;
    }
    return out;
}

namespace {

struct PreparedBox {
    const RgbaVolume* texels;
    glm::dmat4 world_to_unit;
    glm::dvec3 tex_min, tex_max;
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

}  // namespace

ReferenceImage render_reference(const std::vector<ReferenceBox>& boxes, const Camera& cam,
                                double step, double delta0, glm::dvec3 background,
                                WorkerPool& pool) {
    ReferenceImage img;
    img.width = cam.width;
    img.height = cam.height;
    img.rgb.assign(std::size_t(cam.width) * cam.height * 3, 0.0);
    std::vector<PreparedBox> prepared;
    for (const auto& b : boxes)
        prepared.push_back({b.texels, glm::inverse(b.box.unit_to_world), glm::dvec3(b.box.tex_min),
                            glm::dvec3(b.box.tex_max)});
    const double exponent = step / delta0;
    const double eye_d = glm::dot(cam.forward, cam.eye);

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
                glm::dvec3 color(0.0);
                double alpha = 0.0;
                for (double t = lo + step / 2; t < hi && alpha < 1.0 - 1e-7; t += step) {
                    glm::dvec3 p = ray.origin + t * ray.dir;
                    for (const auto& b : prepared) {
                        glm::dvec3 u(b.world_to_unit * glm::dvec4(p, 1.0));
                        if (u.x < 0 || u.y < 0 || u.z < 0 || u.x > 1 || u.y > 1 || u.z > 1) continue;
                        glm::dvec4 s = sample_trilinear(*b.texels, b.tex_min + u * (b.tex_max - b.tex_min));
                        if (s.a <= 0) continue;
                        glm::dvec3 rgb = glm::min(glm::dvec3(s), glm::dvec3(s.a));
                        double a = 1.0 - std::pow(1.0 - std::min(s.a, 1.0), exponent);
                        color += (1.0 - alpha) * rgb * (a / s.a);
                        alpha += (1.0 - alpha) * a;
                    }
                }
                color += (1.0 - alpha) * background;
                double* out = &img.rgb[3 * (py * cam.width + px)];
                for (int c = 0; c < 3; ++c) out[c] = color[c];
            }
    });
    return img;
}

}  // namespace voltex
