#include "render/slice_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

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

// The cut of a box whose corners are `world`, at signed distances `dist` from the plane.
SlicePolygon cut_corners(const SliceBox& box, const std::array<glm::dvec3, 8>& world,
                         const std::array<double, 8>& dist, glm::dvec3 normal) {
    // At most 6 cuts: a plane meets a box in a polygon of at most 6 sides. Corners on the
    // plane can be hit from several edges; duplicates are dropped as they come.
    std::array<Hit, 12> hits;
    std::size_t n = 0;
    const double eps = 1e-9 * glm::length(world[7] - world[0]);
    for (auto [a, b] : kEdges) {
        // Half-open test (a corner on the plane counts as in front): every edge is cut at
        // most once.
        bool a_in = dist[a] >= 0, b_in = dist[b] >= 0;
        if (a_in == b_in) continue;
        double t = dist[a] / (dist[a] - dist[b]);
        Hit h{world[a] + t * (world[b] - world[a]), corner(a) + t * (corner(b) - corner(a))};
        bool dup = false;
        for (std::size_t i = 0; i < n && !dup; ++i) dup = glm::length(hits[i].world - h.world) <= eps;
        if (!dup) hits[n++] = h;
    }
    SlicePolygon out;
    if (n < 3) return out;
    n = std::min<std::size_t>(n, 6);

    glm::dvec3 centroid(0.0);
    for (std::size_t i = 0; i < n; ++i) centroid += hits[i].world;
    centroid /= double(n);
    glm::dvec3 u = glm::normalize(hits[0].world - centroid);
    glm::dvec3 v = glm::cross(normal, u);
    std::array<double, 12> angle{};
    for (std::size_t i = 0; i < n; ++i) {
        glm::dvec3 q = hits[i].world - centroid;
        // A pseudo-angle: monotone in atan2(y, x) over the same range (-2, 2] for (-pi, pi],
        // so the same order and the same first vertex, without the transcendental (this runs
        // for every polygon of every frame).
        const double x = glm::dot(q, u), y = glm::dot(q, v), l1 = std::abs(x) + std::abs(y);
        const double r = l1 > 0 ? x / l1 : 1;
        angle[i] = y >= 0 ? 1 - r : r - 1;
    }
    // Insertion sort by angle: six elements, no allocation.
    for (std::size_t i = 1; i < n; ++i)
        for (std::size_t j = i; j > 0 && angle[j] < angle[j - 1]; --j) {
            std::swap(angle[j], angle[j - 1]);
            std::swap(hits[j], hits[j - 1]);
        }
    glm::dvec3 tmin(box.tex_min), tmax(box.tex_max);
    for (std::size_t i = 0; i < n; ++i) {
        glm::dvec3 tex = tmin + hits[i].unit * (tmax - tmin);
        out.v[i] = {{float(hits[i].world.x), float(hits[i].world.y), float(hits[i].world.z)},
                    {float(tex.x), float(tex.y), float(tex.z)},
                    {0, 0, 0},
                    {box.slab_min.x, box.slab_min.y, box.slab_min.z},
                    {box.slab_max.x, box.slab_max.y, box.slab_max.z},
                    {-kUnbounded, -kUnbounded, -kUnbounded},
                    {kUnbounded, kUnbounded, kUnbounded}};
    }
    out.count = uint32_t(n);
    return out;
}

// A face of `box` on the end of its data (on slab_min or slab_max): the same float where
// voxel_box made both from one voxel index, so the tolerance (1/409,600 of the box's texture
// extent) only absorbs rounding in boxes made otherwise.
bool on_slab_face(const SliceBox& box, int axis, bool high) {
    const double eps = 1e-2 * std::abs(double(box.tex_max[axis]) - double(box.tex_min[axis])) / 4096;
    return high ? box.tex_max[axis] >= box.slab_max[axis] - eps : box.tex_min[axis] <= box.slab_min[axis] + eps;
}

// The box grown at each face, its texture coordinates extended with it:
// - by a half slab of `half_step` (world units along the view direction; 0 without slabs)
//   along its steepest ray from the eye, in every axis (so by at least that in every
//   direction), at the faces where its data ends: its planes then reach every ray whose slab
//   meets it there;
// - by `edge` (world units) at its other faces: neighbouring boxes' polygons then overlap,
//   and ownership keeps one of each fragment.
SliceBox grown(const SliceBox& box, const Camera& cam, double half_step, double edge) {
    double cos_min = 1;
    if (!cam.orthographic && half_step > 0)
        for (int i = 0; i < 8; ++i) {
            const glm::dvec3 r = glm::dvec3(box.unit_to_world * glm::dvec4(corner(i), 1.0)) - cam.eye;
            const double l = glm::length(r);
            cos_min = std::min(cos_min, l > 0 ? glm::dot(r, cam.forward) / l : 0.0);
        }
    const double slab = half_step / std::max(cos_min, 0.05);
    // Unit coordinates per world distance along each axis: the rows of the inverse.
    const glm::dmat3 inv = glm::inverse(glm::dmat3(box.unit_to_world));
    glm::dvec3 lo(0.0), hi(0.0);  // growth of each face, in unit coordinates
    for (int a = 0; a < 3; ++a) {
        const double per_world = glm::length(glm::dvec3(inv[0][a], inv[1][a], inv[2][a]));
        lo[a] = per_world * (half_step > 0 && on_slab_face(box, a, false) ? slab : edge);
        hi[a] = per_world * (half_step > 0 && on_slab_face(box, a, true) ? slab : edge);
    }
    SliceBox big = box;
    big.unit_to_world =
        box.unit_to_world * glm::translate(glm::dmat4(1.0), -lo) * glm::scale(glm::dmat4(1.0), 1.0 + lo + hi);
    const glm::dvec3 t0(box.tex_min), t1(box.tex_max);
    big.tex_min = glm::vec3(t0 - lo * (t1 - t0));
    big.tex_max = glm::vec3(t1 + hi * (t1 - t0));
    return big;
}

// Growth of faces that ownership tests, in pixels. T-junction cracks are as wide as the
// rasteriser's vertex snapping: 1/512 of a pixel on lavapipe (8 subpixel bits), at most 1/32
// where a device has the 4 bits Vulkan requires. A whole pixel cost 15% of the MRI brain's
// frame on lavapipe (oblique faces move their cuts by several pixels, all shaded and
// discarded); an eighth cost nothing measurable.
constexpr double kEdgeMargin = 0.125;

// The world size of a pixel (the larger of its width and height) at the far end of `box`:
// planes face the camera, so a perspective projection scales each by its depth alone.
double pixel_size(const SliceBox& box, const Camera& cam) {
    const double sx = 2.0 / (std::abs(cam.proj[0][0]) * cam.width), sy = 2.0 / (std::abs(cam.proj[1][1]) * cam.height);
    if (cam.orthographic) return std::max(sx, sy);
    double far = cam.near_plane;
    for (int i = 0; i < 8; ++i)
        far = std::max(far, glm::dot(glm::dvec3(box.unit_to_world * glm::dvec4(corner(i), 1.0)) - cam.eye, cam.forward));
    return far * std::max(sx, sy);
}

}  // namespace

SlicePolygon cut_box(const SliceBox& box, glm::dvec3 normal, double d) {
    std::array<glm::dvec3, 8> world;
    std::array<double, 8> dist;
    for (int c = 0; c < 8; ++c) {
        world[c] = glm::dvec3(box.unit_to_world * glm::dvec4(corner(c), 1.0));
        dist[c] = glm::dot(normal, world[c]) - d;
    }
    return cut_corners(box, world, dist, normal);
}

namespace {

// `plane` moved back by the furthest a slab of this polygon reaches across it: a slab keeps
// its part on the kept side (the shader cuts it at the plane), so the polygon keeps every
// point whose slab reaches the kept side. The slab at p runs p + u w, u in [-1, 1], with w
// half a slice along the ray (`depth` the plane's distance from the eye along the view axis);
// n.w is affine in p on the plane, so its largest magnitude is at a vertex.
ClipPlane slab_reach(const ClipPlane& plane, const SlicePolygon& poly, const Camera& cam, double depth,
                     double half_step) {
    const glm::dvec3 n(plane);
    double reach = cam.orthographic ? std::abs(glm::dot(n, cam.forward)) * half_step : 0.0;
    if (!cam.orthographic)
        for (uint32_t i = 0; i < poly.count; ++i) {
            const glm::dvec3 p(poly.v[i].pos[0], poly.v[i].pos[1], poly.v[i].pos[2]);
            reach = std::max(reach, std::abs(glm::dot(n, p - cam.eye)) * half_step / depth);
        }
    ClipPlane grown = plane;
    grown.w += reach;
    return grown;
}

}  // namespace

void clip_polygon(SlicePolygon& poly, const ClipPlane& plane) {
    if (poly.count == 0) return;
    auto dist = [&](const SliceVertex& v) {
        return plane.x * v.pos[0] + plane.y * v.pos[1] + plane.z * v.pos[2] + plane.w;
    };
    SlicePolygon out;
    for (uint32_t i = 0; i < poly.count; ++i) {
        const SliceVertex& a = poly.v[i];
        const SliceVertex& b = poly.v[(i + 1) % poly.count];
        const double da = dist(a), db = dist(b);
        if (da >= 0) out.v[out.count++] = a;
        // Strictly opposite sides only: a vertex on the plane is kept once, as itself.
        if (((da > 0 && db < 0) || (da < 0 && db > 0)) && out.count < out.v.size()) {
            const float t = float(da / (da - db));
            SliceVertex m = a;  // box_lo, box_hi: the polygon's
            for (int k = 0; k < 3; ++k) {
                m.pos[k] = a.pos[k] + t * (b.pos[k] - a.pos[k]);
                m.tex[k] = a.tex[k] + t * (b.tex[k] - a.tex[k]);
                m.half_slab[k] = a.half_slab[k] + t * (b.half_slab[k] - a.half_slab[k]);
            }
            out.v[out.count++] = m;
        }
    }
    poly = out.count >= 3 ? out : SlicePolygon{};
}

std::vector<SliceVertex> slice_polygon(const SliceBox& box, glm::dvec3 normal, double d) {
    SlicePolygon p = cut_box(box, normal, d);
    return {p.v.begin(), p.v.begin() + p.count};
}

SliceGeometry build_section_geometry(const std::vector<SliceBox>& boxes, const ClipPlane& plane,
                                     const std::vector<ClipPlane>& clip_planes) {
    SliceGeometry g;
    const glm::dvec3 n(plane);
    for (uint32_t b = 0; b < boxes.size(); ++b) {
        SlicePolygon poly = cut_box(boxes[b], n, -plane.w);
        for (const ClipPlane& c : clip_planes) clip_polygon(poly, c);
        if (poly.count == 0) continue;
        ++g.polygons;
        const uint32_t first = uint32_t(g.vertices.size());
        for (uint32_t i = 1; i + 1 < poly.count; ++i) {
            g.vertices.push_back(poly.v[0]);
            g.vertices.push_back(poly.v[i]);
            g.vertices.push_back(poly.v[i + 1]);
        }
        g.draws.push_back({b, first, uint32_t(g.vertices.size()) - first});
    }
    g.planes = g.polygons > 0 ? 1 : 0;
    g.plane_starts = {0};
    if (g.planes) g.plane_starts.push_back(uint32_t(g.vertices.size())), g.plane_numbers.push_back(0);
    g.segment_starts = {0, uint32_t(g.vertices.size())};
    return g;
}

namespace {

// A hull's six face planes, outward: n.p - d > 0 outside.
struct ScreenRect {
    double x0 = -1e300, y0 = -1e300, x1 = 1e300, y1 = 1e300;  // normalised device coordinates
    bool overlaps(const ScreenRect& o) const { return x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1; }
};

struct Hull {
    ScreenRect screen;  // of the corners; everywhere if one lies behind the eye
    std::array<glm::dvec3, 8> corners;
    std::array<glm::dvec4, 6> faces;  // (n, d)
    double lo = 0, hi = 0;            // depth along the view direction
    double size = 0;
};

Hull make_hull(const SliceBox& box, const Camera& cam) {
    const glm::dvec3 forward = cam.forward;
    Hull h;
    glm::dvec3 centre(0.0);
    for (int i = 0; i < 8; ++i) centre += (h.corners[i] = glm::dvec3(box.unit_to_world * glm::dvec4(corner(i), 1.0)));
    centre /= 8.0;
    h.size = glm::length(h.corners[7] - h.corners[0]);
    for (int a = 0; a < 3; ++a) {
        const int e1 = 1 << ((a + 1) % 3), e2 = 1 << ((a + 2) % 3);
        for (int side = 0; side < 2; ++side) {
            const int c0 = side << a;
            glm::dvec3 n = glm::normalize(glm::cross(h.corners[c0 | e1] - h.corners[c0], h.corners[c0 | e2] - h.corners[c0]));
            if (glm::dot(n, centre - h.corners[c0]) > 0) n = -n;
            h.faces[2 * a + side] = glm::dvec4(n, glm::dot(n, h.corners[c0]));
        }
    }
    h.lo = std::numeric_limits<double>::max(), h.hi = -h.lo;
    for (const glm::dvec3& c : h.corners) h.lo = std::min(h.lo, glm::dot(forward, c)), h.hi = std::max(h.hi, glm::dot(forward, c));
    ScreenRect r{1e300, 1e300, -1e300, -1e300};
    bool behind = false;
    for (const glm::dvec3& c : h.corners) {
        const glm::dvec4 p = cam.view_proj * glm::dvec4(c, 1.0);
        if (p.w <= 1e-9) {
            behind = true;
            break;
        }
        r.x0 = std::min(r.x0, p.x / p.w), r.x1 = std::max(r.x1, p.x / p.w);
        r.y0 = std::min(r.y0, p.y / p.w), r.y1 = std::max(r.y1, p.y / p.w);
    }
    if (!behind) h.screen = r;
    return h;
}

// +1: some face plane of `a` has all of `b` outside it and the view crosses it from a's
// side (a comes first along every ray that meets both); -1: the other way; 0: none found.
int face_order(const Hull& a, const Hull& b, const Camera& cam) {
    const double tol = 1e-9 * std::max(a.size, b.size);
    for (const glm::dvec4& f : a.faces) {
        const glm::dvec3 n(f);
        bool all_out = true;
        for (const glm::dvec3& q : b.corners)
            if (glm::dot(n, q) - f.w < -tol) {
                all_out = false;
                break;
            }
        if (!all_out) continue;
        const bool a_first = cam.orthographic ? glm::dot(n, cam.forward) >= 0 : glm::dot(n, cam.eye) - f.w <= 0;
        return a_first ? 1 : -1;
    }
    return 0;
}

// Clusters of groups whose hulls interpenetrate (no face plane separates them: they must be
// drawn plane by plane together), and the clusters nearest first.
struct Visibility {
    std::vector<uint32_t> cluster_of;  // per group
    std::vector<uint32_t> rank;        // clusters, nearest first
};

std::optional<Visibility> visibility_order(const std::vector<SliceBox>& hulls, const Camera& cam) {
    const uint32_t n = uint32_t(hulls.size());
    std::vector<Hull> h;
    h.reserve(n);
    for (const SliceBox& b : hulls) h.push_back(make_hull(b, cam));
    // Union-find over interpenetrating pairs; the ordered pairs kept for the clusters' order.
    std::vector<uint32_t> parent(n);
    for (uint32_t i = 0; i < n; ++i) parent[i] = i;
    auto root = [&](uint32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    };
    std::vector<std::pair<uint32_t, uint32_t>> ordered;  // (first, second)
    for (uint32_t i = 0; i < n; ++i)
        for (uint32_t j = i + 1; j < n; ++j) {
            // No ray meets both where their pictures do not overlap: no order needed (and an
            // order made up for them could contradict the others).
            if (!h[i].screen.overlaps(h[j].screen)) continue;
            // A face plane between them, else depth intervals apart (the nearer first along
            // every ray), else they interpenetrate.
            int o = face_order(h[i], h[j], cam);
            if (o == 0) o = -face_order(h[j], h[i], cam);
            if (o == 0 && h[i].hi <= h[j].lo) o = 1;
            if (o == 0 && h[j].hi <= h[i].lo) o = -1;
            if (o == 0) parent[root(i)] = root(j);
            else ordered.emplace_back(o > 0 ? i : j, o > 0 ? j : i);
        }
    Visibility v;
    v.cluster_of.resize(n);
    std::vector<uint32_t> cluster_id(n, UINT32_MAX);
    uint32_t clusters = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t r = root(i);
        if (cluster_id[r] == UINT32_MAX) cluster_id[r] = clusters++;
        v.cluster_of[i] = cluster_id[r];
    }
    // The order between clusters can be cyclic where a cluster is not convex (two
    // interpenetrating volumes, and a brick of a third in front of one and behind the other):
    // the clusters of each strongly connected component merge (drawn plane by plane together,
    // always right), which leaves an order without cycles.
    std::vector<std::vector<uint32_t>> after(clusters), before(clusters);
    for (auto [a, b] : ordered) {
        const uint32_t ca = v.cluster_of[a], cb = v.cluster_of[b];
        if (ca == cb) continue;
        after[ca].push_back(cb);
        before[cb].push_back(ca);
    }
    // Kosaraju, without recursion: finish order on `after`, then components on `before`.
    std::vector<uint32_t> finish;
    std::vector<uint8_t> seen(clusters, 0);
    std::vector<std::pair<uint32_t, std::size_t>> stack;
    for (uint32_t s0 = 0; s0 < clusters; ++s0) {
        if (seen[s0]) continue;
        seen[s0] = 1;
        stack.push_back({s0, 0});
        while (!stack.empty()) {
            auto& [c, e] = stack.back();
            if (e < after[c].size()) {
                const uint32_t k = after[c][e++];
                if (!seen[k]) seen[k] = 1, stack.push_back({k, 0});
            } else {
                finish.push_back(c);
                stack.pop_back();
            }
        }
    }
    std::vector<uint32_t> component(clusters, UINT32_MAX);
    uint32_t components = 0;
    for (auto it = finish.rbegin(); it != finish.rend(); ++it) {
        if (component[*it] != UINT32_MAX) continue;
        std::vector<uint32_t> todo = {*it};
        component[*it] = components;
        while (!todo.empty()) {
            const uint32_t c = todo.back();
            todo.pop_back();
            for (uint32_t k : before[c])
                if (component[k] == UINT32_MAX) component[k] = components, todo.push_back(k);
        }
        ++components;
    }
    std::vector<double> comp_near(components, std::numeric_limits<double>::max());
    for (uint32_t i = 0; i < n; ++i) {
        v.cluster_of[i] = component[v.cluster_of[i]];
        comp_near[v.cluster_of[i]] = std::min(comp_near[v.cluster_of[i]], h[i].lo);
    }
    std::vector<std::vector<uint32_t>> comp_after(components);
    std::vector<uint32_t> before_count(components, 0);
    for (auto [a, b] : ordered) {
        const uint32_t ca = v.cluster_of[a], cb = v.cluster_of[b];
        if (ca == cb) continue;
        comp_after[ca].push_back(cb);
        ++before_count[cb];
    }
    // Kahn's algorithm; among the ready, the nearest first (stable frames).
    std::vector<uint32_t> ready;
    for (uint32_t c = 0; c < components; ++c)
        if (before_count[c] == 0) ready.push_back(c);
    while (!ready.empty()) {
        auto it = std::min_element(ready.begin(), ready.end(),
                                   [&](uint32_t a, uint32_t b) { return comp_near[a] < comp_near[b]; });
        const uint32_t c = *it;
        ready.erase(it);
        v.rank.push_back(c);
        for (uint32_t k : comp_after[c])
            if (--before_count[k] == 0) ready.push_back(k);
    }
    if (v.rank.size() != components) return std::nullopt;  // cannot happen: components have no cycle
    return v;
}

}  // namespace

void build_slice_geometry(SliceGeometry& g, const std::vector<SliceBox>& boxes, const Camera& cam,
                          glm::dvec3 scene_centre, double step, const std::vector<ClipPlane>& clip_planes,
                          SliceOrder order, const SliceGrouping& grouping) {
    const std::vector<uint32_t>& groups = grouping.groups;
    g.vertices.clear();
    g.draws.clear();
    g.planes = g.polygons = 0;
    g.plane_starts.assign(1, 0);
    g.plane_numbers.clear();
    g.segment_starts.clear();
    g.group_major = false;
    if (boxes.empty()) return;
    if (!(step > 0) || !std::isfinite(step))
        throw Error("--spacing: slice spacing must be a positive number");
    if (clip_planes.size() > kMaxClipPlanes)
        throw Error("--clip-plane: at most " + std::to_string(kMaxClipPlanes) + " clip planes, not " +
                    std::to_string(clip_planes.size()));
    if (!groups.empty() && groups.size() != boxes.size())
        throw Error("slice geometry: " + std::to_string(groups.size()) + " draw groups for " +
                    std::to_string(boxes.size()) + " boxes");
    for (uint32_t gi : groups)
        if (!grouping.hulls.empty() && gi >= grouping.hulls.size())
            throw Error("slice geometry: a box of group " + std::to_string(gi) + " has no hull");
    auto group_of = [&](uint32_t b) { return groups.empty() ? b : groups[b]; };
    const glm::dvec3 n = cam.forward;
    const double eye_d = glm::dot(n, cam.eye);

    // Each box grown (see grown): with slabs by half a slice where its data ends, and by
    // kEdgeMargin of a pixel at its other faces, so that neighbours' polygons overlap by more
    // than any rasterisation crack; and the part of the planes it owns: its own texture box,
    // unbounded at faces that slabs cut. The planes that meet a box are those that meet what
    // it reaches (the box grown for slabs only): the edge margin widens their polygons, it
    // adds no plane, which would own nothing.
    const double half_slab = grouping.slabs ? 0.5 * step : 0.0;
    std::vector<SliceBox> sliced;
    sliced.reserve(boxes.size());
    for (const SliceBox& box : boxes) sliced.push_back(grown(box, cam, half_slab, kEdgeMargin * pixel_size(box, cam)));
    struct Own {
        float lo[3], hi[3];
    };
    std::vector<Own> own(boxes.size());
    for (std::size_t b = 0; b < boxes.size(); ++b)
        for (int a = 0; a < 3; ++a) {
            const bool lo_cut = grouping.slabs && on_slab_face(boxes[b], a, false);
            const bool hi_cut = grouping.slabs && on_slab_face(boxes[b], a, true);
            own[b].lo[a] = lo_cut ? -kUnbounded : boxes[b].tex_min[a];
            own[b].hi[a] = hi_cut ? kUnbounded : boxes[b].tex_max[a];
        }

    // Each box's corners and their depths along the view direction, once per frame: a plane
    // then costs only the boxes it cuts.
    struct Corners {
        std::array<glm::dvec3, 8> world;
        std::array<double, 8> depth;
        double lo, hi;
    };
    std::vector<Corners> corners(boxes.size());
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        Corners& c = corners[b];
        c.lo = std::numeric_limits<double>::max(), c.hi = -c.lo;
        const SliceBox reach = grouping.slabs ? grown(boxes[b], cam, half_slab, 0.0) : boxes[b];
        for (int i = 0; i < 8; ++i) {
            c.world[i] = glm::dvec3(sliced[b].unit_to_world * glm::dvec4(corner(i), 1.0));
            c.depth[i] = glm::dot(n, c.world[i]);
            const double depth = glm::dot(n, glm::dvec3(reach.unit_to_world * glm::dvec4(corner(i), 1.0)));
            c.lo = std::min(c.lo, depth);
            c.hi = std::max(c.hi, depth);
        }
        lo = std::min(lo, c.lo);
        hi = std::max(hi, c.hi);
    }
    lo = std::max(lo, eye_d + cam.near_plane);
    if (lo >= hi) return;

    // Planes at anchor + (k + 1/2) * step: anchoring at the scene centre keeps them still
    // while the camera only zooms, and the half step keeps them off the faces of boxes
    // centred there.
    const double anchor = glm::dot(n, scene_centre);
    const double k_lo = std::ceil((lo - anchor) / step - 0.5);
    const double k_hi = std::floor((hi - anchor) / step - 0.5);
    if (k_hi < k_lo) return;
    if (k_hi - k_lo + 1 > kMaxSlicePlanes)
        throw Error("--spacing: " + std::to_string(step) + " would need " +
                    std::to_string(k_hi - k_lo + 1) + " slices (at most " +
                    std::to_string(kMaxSlicePlanes) + "); use a larger spacing");

    // World -> texture coordinates of each box, for the back samples.
    std::vector<glm::dmat4> world_to_tex(boxes.size());
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        glm::dvec3 t0(boxes[b].tex_min), t1(boxes[b].tex_max);
        glm::dmat4 unit_to_tex = glm::translate(glm::dmat4(1.0), t0) * glm::scale(glm::dmat4(1.0), t1 - t0);
        world_to_tex[b] = unit_to_tex * glm::inverse(boxes[b].unit_to_world);
    }

    // A sweep: boxes enter the active list as the planes reach them (sorted by their near or
    // far end, whichever the planes meet first) and leave once passed.
    const bool near_first = order == SliceOrder::FrontToBack;
    std::vector<uint32_t> entering(boxes.size());
    for (uint32_t b = 0; b < boxes.size(); ++b) entering[b] = b;
    std::sort(entering.begin(), entering.end(), [&](uint32_t a, uint32_t b) {
        return near_first ? corners[a].lo < corners[b].lo : corners[a].hi > corners[b].hi;
    });
    std::size_t next = 0;
    std::vector<uint32_t> active;
    g.vertices.reserve(boxes.size() * 64);

    // Group-major: the polygons of each cluster of groups wait in `pending` until the
    // segment ends, then go out cluster by cluster in visibility order (reversed for back to
    // front); within a cluster, plane by plane. Without an order, everything plane by plane.
    Visibility order_of;  // empty rank: plane by plane
    if (grouping.hulls.size() > 1 && !groups.empty())
        if (std::optional<Visibility> found = visibility_order(grouping.hulls, cam)) order_of = std::move(*found);
    if (order_of.rank.size() < 2) order_of.rank.clear();  // one cluster: plane order is that order
    if (!near_first) std::reverse(order_of.rank.begin(), order_of.rank.end());
    const bool by_cluster = !order_of.rank.empty();
    g.group_major = by_cluster;
    struct Pending {
        std::vector<SliceVertex> vertices;
        std::vector<DrawRange> draws;  // first_vertex relative to `vertices`
    };
    std::vector<Pending> pending(order_of.rank.size());
    auto add_draw = [&](std::vector<DrawRange>& draws, uint32_t b, uint32_t first, uint32_t count) {
        if (!draws.empty() && group_of(draws.back().box) == group_of(b) &&
            draws.back().first_vertex + draws.back().vertex_count == first)
            draws.back().vertex_count += count;
        else
            draws.push_back({b, first, count});
    };
    auto flush = [&] {
        if (!by_cluster) return;
        for (uint32_t c : order_of.rank) {
            Pending& p = pending[c];
            const uint32_t base = uint32_t(g.vertices.size());
            g.vertices.insert(g.vertices.end(), p.vertices.begin(), p.vertices.end());
            for (const DrawRange& d : p.draws) add_draw(g.draws, d.box, base + d.first_vertex, d.vertex_count);
            p.vertices.clear();
            p.draws.clear();
        }
    };
    const int64_t seg_planes = grouping.segment_planes;
    auto segment_of = [&](double k) -> int64_t {
        return seg_planes > 0 ? int64_t(std::floor(k / double(seg_planes))) : 0;
    };
    int64_t segment = std::numeric_limits<int64_t>::min();
    for (double j = 0; j <= k_hi - k_lo; j += 1) {
        const double k = near_first ? k_lo + j : k_hi - j;
        const double d = anchor + (k + 0.5) * step;
        while (next < entering.size() &&
               (near_first ? corners[entering[next]].lo <= d : corners[entering[next]].hi >= d))
            active.push_back(entering[next++]);
        std::erase_if(active, [&](uint32_t b) { return near_first ? corners[b].hi < d : corners[b].lo > d; });
        if (d <= eye_d + cam.near_plane || active.empty()) continue;
        // Boxes of one draw group next to each other, so their polygons share a draw.
        std::sort(active.begin(), active.end(), [&](uint32_t a, uint32_t b) {
                return group_of(a) != group_of(b) ? group_of(a) < group_of(b) : a < b;
            });
        // Half a slice further along each viewing ray: a fixed offset for parallel rays, a
        // scaling about the eye for perspective ones.
        const double depth = d - eye_d, scale = (depth + step / 2) / depth;
        bool cut = false;
        for (uint32_t b : active) {
            std::array<double, 8> dist;
            for (int i = 0; i < 8; ++i) dist[i] = corners[b].depth[i] - d;
            SlicePolygon poly = cut_corners(sliced[b], corners[b].world, dist, n);
            for (const ClipPlane& c : clip_planes)
                clip_polygon(poly, grouping.slabs ? slab_reach(c, poly, cam, d - eye_d, step / 2) : c);
            if (poly.count == 0) continue;
            if (!cut && segment_of(k) != segment) {
                flush();
                g.segment_starts.push_back(uint32_t(g.vertices.size()));
                segment = segment_of(k);
            }
            cut = true;
            ++g.polygons;
            for (uint32_t i = 0; i < poly.count; ++i) {
                SliceVertex& vx = poly.v[i];
                glm::dvec3 p(vx.pos[0], vx.pos[1], vx.pos[2]);
                glm::dvec3 back = cam.orthographic ? p + (step / 2) * n : cam.eye + (p - cam.eye) * scale;
                glm::dvec3 t(world_to_tex[b] * glm::dvec4(back - p, 0.0));
                vx.half_slab[0] = float(t.x), vx.half_slab[1] = float(t.y), vx.half_slab[2] = float(t.z);
                std::copy(own[b].lo, own[b].lo + 3, vx.own_lo);
                std::copy(own[b].hi, own[b].hi + 3, vx.own_hi);
            }
            Pending* p = by_cluster ? &pending[order_of.cluster_of[groups[b]]] : nullptr;
            std::vector<SliceVertex>& out = p ? p->vertices : g.vertices;
            const uint32_t first = uint32_t(out.size());
            for (uint32_t i = 1; i + 1 < poly.count; ++i) {
                out.push_back(poly.v[0]);
                out.push_back(poly.v[i]);
                out.push_back(poly.v[i + 1]);
            }
            add_draw(p ? p->draws : g.draws, b, first, uint32_t(out.size()) - first);
        }
        if (cut) {
            ++g.planes;
            if (!by_cluster) {
                g.plane_starts.push_back(uint32_t(g.vertices.size()));
                g.plane_numbers.push_back(int64_t(k));
            }
        }
    }
    flush();
    g.segment_starts.push_back(uint32_t(g.vertices.size()));
}

SliceGeometry build_slice_geometry(const std::vector<SliceBox>& boxes, const Camera& cam,
                                   glm::dvec3 scene_centre, double step,
                                   const std::vector<ClipPlane>& clip_planes, SliceOrder order,
                                   const SliceGrouping& grouping) {
    SliceGeometry g;
    build_slice_geometry(g, boxes, cam, scene_centre, step, clip_planes, order, grouping);
    return g;
}

}  // namespace voltex
