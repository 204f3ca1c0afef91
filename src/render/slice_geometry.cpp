#include "render/slice_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "util/error.h"

namespace voltex {
namespace {

// Corner i of the unit cube: bit 0 -> x, bit 1 -> y, bit 2 -> z.
glm::dvec3 corner(int i) { return glm::dvec3(i & 1, (i >> 1) & 1, (i >> 2) & 1); }

// The 12 edges as pairs of corners differing in one bit.
constexpr std::array<std::array<int, 2>, 12> kEdges = {{
    {0, 1}, {2, 3}, {4, 5}, {6, 7},  // along x
    {0, 2}, {1, 3}, {4, 6}, {5, 7},  // along y
    {0, 4}, {1, 5}, {2, 6}, {3, 7},  // along z
}};

struct Hit {
    glm::dvec3 world, unit;
};

}  // namespace

std::vector<SliceVertex> slice_polygon(const SliceBox& box, glm::dvec3 normal, double d) {
    std::array<glm::dvec3, 8> world;
    std::array<double, 8> dist;
    for (int i = 0; i < 8; ++i) {
        world[i] = glm::dvec3(box.unit_to_world * glm::dvec4(corner(i), 1.0));
        dist[i] = glm::dot(normal, world[i]) - d;
    }
    std::vector<Hit> hits;
    hits.reserve(6);
    for (auto [a, b] : kEdges) {
        // Half-open test (a corner on the plane counts as in front): every edge is cut at
        // most once. A corner on the plane can still be hit from several edges; the
        // duplicates are removed below.
        bool a_in = dist[a] >= 0, b_in = dist[b] >= 0;
        if (a_in == b_in) continue;
        double t = dist[a] / (dist[a] - dist[b]);
        hits.push_back({world[a] + t * (world[b] - world[a]),
                        corner(a) + t * (corner(b) - corner(a))});
    }
    const double eps = 1e-9 * glm::length(world[7] - world[0]);
    for (std::size_t i = 0; i < hits.size(); ++i)
        for (std::size_t j = hits.size() - 1; j > i; --j)
            if (glm::length(hits[i].world - hits[j].world) <= eps) hits.erase(hits.begin() + long(j));
    std::vector<SliceVertex> out;
    if (hits.size() < 3) return out;

    glm::dvec3 centroid(0.0);
    for (auto& h : hits) centroid += h.world;
    centroid /= double(hits.size());
    glm::dvec3 u = glm::normalize(hits[0].world - centroid);
    glm::dvec3 v = glm::cross(normal, u);
    std::sort(hits.begin(), hits.end(), [&](const Hit& p, const Hit& q) {
        glm::dvec3 a = p.world - centroid, b = q.world - centroid;
        return std::atan2(glm::dot(a, v), glm::dot(a, u)) < std::atan2(glm::dot(b, v), glm::dot(b, u));
    });
    glm::dvec3 tmin(box.tex_min), tmax(box.tex_max);
    for (auto& h : hits) {
        glm::dvec3 tex = tmin + h.unit * (tmax - tmin);
        out.push_back({{float(h.world.x), float(h.world.y), float(h.world.z)},
                       {float(tex.x), float(tex.y), float(tex.z)}});
    }
    return out;
}

SliceGeometry build_slice_geometry(const std::vector<SliceBox>& boxes, const Camera& cam,
                                   glm::dvec3 scene_centre, double step) {
    SliceGeometry g;
    if (boxes.empty()) return g;
    if (!(step > 0) || !std::isfinite(step))
        throw Error("--spacing: slice spacing must be a positive number");
    const glm::dvec3 n = cam.forward;
    const double eye_d = glm::dot(n, cam.eye);

    // Depth range of all boxes, measured along the view direction.
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const auto& b : boxes)
        for (int i = 0; i < 8; ++i) {
            double d = glm::dot(n, glm::dvec3(b.unit_to_world * glm::dvec4(corner(i), 1.0)));
            lo = std::min(lo, d);
            hi = std::max(hi, d);
        }
    lo = std::max(lo, eye_d + cam.near_plane);
    if (lo >= hi) return g;

    // Planes at anchor + (k + 1/2) * step: anchoring at the scene centre keeps them still
    // while the camera only zooms, and the half step keeps them off the faces of boxes
    // centred there.
    const double anchor = glm::dot(n, scene_centre);
    const double k_lo = std::ceil((lo - anchor) / step - 0.5);
    const double k_hi = std::floor((hi - anchor) / step - 0.5);
    if (k_hi < k_lo) return g;
    if (k_hi - k_lo + 1 > kMaxSlicePlanes)
        throw Error("--spacing: " + std::to_string(step) + " would need " +
                    std::to_string(k_hi - k_lo + 1) + " slices (at most " +
                    std::to_string(kMaxSlicePlanes) + "); use a larger spacing");

    for (double k = k_hi; k >= k_lo; k -= 1) {  // far to near
        const double d = anchor + (k + 0.5) * step;
        if (d <= eye_d + cam.near_plane) continue;
        bool cut = false;
        for (uint32_t b = 0; b < boxes.size(); ++b) {
            auto poly = slice_polygon(boxes[b], n, d);
            if (poly.empty()) continue;
            cut = true;
            ++g.polygons;
            uint32_t first = uint32_t(g.vertices.size());
            for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
                g.vertices.push_back(poly[0]);
                g.vertices.push_back(poly[i]);
                g.vertices.push_back(poly[i + 1]);
            }
            uint32_t count = uint32_t(g.vertices.size()) - first;
            if (!g.draws.empty() && g.draws.back().box == b &&
                g.draws.back().first_vertex + g.draws.back().vertex_count == first)
                g.draws.back().vertex_count += count;
            else
                g.draws.push_back({b, first, count});
        }
        if (cut) ++g.planes;
    }
    return g;
}

}  // namespace voltex
