// View-aligned proxy slices (docs/architecture.md, section 6, "Slice geometry").
//
// Every box (a volume, or one brick of it) is cut by one shared family of planes
// perpendicular to the view direction, spaced `step` apart in world units and anchored at
// the scene centre, so that bricks and volumes stitch without seams. Each cut is a convex
// polygon of 3 to 6 vertices, triangulated as a fan into a triangle list. Draw ranges come
// out in one global back-to-front order: plane by plane, farthest first.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "render/render_modes.h"

namespace voltex {

// A box to slice: the unit cube [0,1]^3 mapped into the world, and the texture coordinates
// its corners take (a brick with a border samples only the inside of its image).
// `slab_min`..`slab_max`: where the data the box samples ends, in the same texture
// coordinates (the brick's interior, cut by a crop): composite slabs stop there, and
// the box's faces that lie on it are grown for them (SliceGrouping::slabs). Other faces
// border more of the same texture, which the slabs may pass into as samples do.
struct SliceBox {
    glm::dmat4 unit_to_world{1.0};
    glm::vec3 tex_min{0.0f}, tex_max{1.0f};
    glm::vec3 slab_min{0.0f}, slab_max{1.0f};
};

struct SliceVertex {
    float pos[3];       // world
    float tex[3];       // 3D texture coordinate
    // Texture offset to the point half a slice further along the viewing ray: the slab a
    // slice stands for runs from tex - half_slab to tex + half_slab (pre-integration's front
    // and back samples). Half a slice nearer is the same offset backwards, for perspective
    // rays too (both scale the ray about the eye by the same amount).
    float half_slab[3];
    // Slabs: the texture box the shader keeps of each slab (the box's
    // slab_min..slab_max), so that no slab passes where its data ends and the slabs of
    // bricks meet exactly at their faces (SliceGrouping::slabs). The same for a whole polygon.
    float box_lo[3], box_hi[3];
    // The part of the plane the polygon draws: the fragments whose texture coordinate lies in
    // [own_lo, own_hi). Boxes are sliced grown a little past their faces and each keeps only
    // its own box, so where boxes meet (an empty-space box beside two smaller ones, edges cut
    // from different matrices) every fragment is drawn once: rasterised edges leave cracks
    // at T-junctions. Unbounded (+-kUnbounded) where a face needs no test. Flat, like box_lo.
    float own_lo[3], own_hi[3];
};

// An ownership bound that every texture coordinate passes.
inline constexpr float kUnbounded = 1e30f;

// A convex cut of a box: 0 or 3..6 vertices in order around their centroid, and one more
// for each clip plane that cuts it.
struct SlicePolygon {
    std::array<SliceVertex, 6 + kMaxClipPlanes> v{};
    uint32_t count = 0;
};

// Keeps the part of `poly` on the kept side of `plane` (Sutherland-Hodgman on one convex
// polygon; texture coordinates are affine in position, so they interpolate exactly).
void clip_polygon(SlicePolygon& poly, const ClipPlane& plane);

// The polygon where the plane dot(normal, p) = d cuts the box (half_slab left zero).
SlicePolygon cut_box(const SliceBox& box, glm::dvec3 normal, double d);
// The same as a vector, for tests.
std::vector<SliceVertex> slice_polygon(const SliceBox& box, glm::dvec3 normal, double d);

struct DrawRange {
    uint32_t box;           // index into the boxes given to build_slice_geometry (the first
                            // of the range: the others are of its draw group)
    uint32_t first_vertex;
    uint32_t vertex_count;  // a triangle list
};

struct SliceGeometry {
    std::vector<SliceVertex> vertices;
    std::vector<DrawRange> draws;  // in plane order; consecutive ranges of one box merged
    uint32_t planes = 0;           // planes that cut at least one box
    uint32_t polygons = 0;
    // The first vertex of each plane that cuts a box, in draw order, and one past the last
    // vertex at the end (planes + 1 entries): where a front-to-back frame may pause.
    std::vector<uint32_t> plane_starts;
    // The number k of each of those planes (at anchor + (k + 1/2) * step): the same plane has
    // the same k whatever boxes it cuts, so pauses placed by k do not move with the boxes.
    std::vector<int64_t> plane_numbers;
    // The first vertex of each segment (planes k with the same floor(k / segment_planes))
    // and one past the last vertex: where a front-to-back frame refreshes its mask.
    std::vector<uint32_t> segment_starts;
    bool group_major = false;  // within a segment, each group's planes together (see below)
};

enum class SliceOrder { BackToFront, FrontToBack };

// How boxes draw: `groups` (one per box, or empty: each box its own) says which boxes draw
// with the same bindings (parts of one brick's texture). With `hulls` (one box per group,
// holding all of its boxes; disjoint), the groups are drawn one after another in visibility
// order within each segment, each with all of its planes in a row, so a frame takes about
// one draw per group and segment instead of one per group and plane. That is exact: for
// disjoint convex hulls, every ray meets one entirely before the other, and the order found
// (by face planes of the hulls that separate them) says which. Groups whose hulls are not
// separated by a face plane (interpenetrating volumes) form a cluster, drawn plane by plane
// among themselves and as one unit in the order. With one cluster, or no hulls, the planes
// are drawn in order across all groups (plane_starts and plane_numbers are filled then).
// `segment_planes`: planes per segment (0: one segment).
// `slabs`: the slices stand for slabs that the shader cuts to each vertex's box (every
// composite render) and at the clip planes: a box is then sliced grown by half a slab along every ray at the faces where
// its data ends, so that its planes reach every ray whose slab meets it, not only those whose
// plane does; those faces need no ownership test (own_lo, own_hi), the slab cut decides.
// Every other face of every box is grown by the same margin and tested for ownership.
struct SliceGrouping {
    std::vector<uint32_t> groups;
    std::vector<SliceBox> hulls;
    uint32_t segment_planes = 0;
    bool slabs = false;
};

// Hard cap on planes, so a tiny spacing fails with a message instead of exhausting memory.
constexpr uint32_t kMaxSlicePlanes = 200000;

// Slices all boxes for the camera, planes in `order`. `step` is the plane spacing in world units; planes at or
// in front of the near plane are left out, and every polygon is clipped by `clip_planes`
// (at most kMaxClipPlanes). Each vertex also gets its half-slab texture offset along its
// viewing ray (the slab's ends may lie outside the box). Throws voltex::Error if more than
// kMaxSlicePlanes planes would be needed. Consecutive polygons of one group share a draw
// range. Cost: O(boxes log boxes + polygons + hulls^2) a frame.
SliceGeometry build_slice_geometry(const std::vector<SliceBox>& boxes, const Camera& cam,
                                   glm::dvec3 scene_centre, double step,
                                   const std::vector<ClipPlane>& clip_planes = {},
                                   SliceOrder order = SliceOrder::BackToFront,
                                   const SliceGrouping& grouping = {});
// The same into `g`, whose vectors keep their capacity: a renderer that slices every frame
// into one SliceGeometry neither faults in fresh pages nor regrows the vertices after its
// first frame (which were two thirds of the time on 284,000 polygons).
void build_slice_geometry(SliceGeometry& g, const std::vector<SliceBox>& boxes, const Camera& cam,
                          glm::dvec3 scene_centre, double step, const std::vector<ClipPlane>& clip_planes,
                          SliceOrder order, const SliceGrouping& grouping);

// The polygons where one plane (n.p + d = 0) cuts the boxes, for a section view: one
// "slice" per box, clipped by `clip_planes`.
SliceGeometry build_section_geometry(const std::vector<SliceBox>& boxes, const ClipPlane& plane,
                                     const std::vector<ClipPlane>& clip_planes = {});

}  // namespace voltex
