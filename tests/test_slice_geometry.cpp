#include <cmath>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "render/camera.h"
#include "render/slice_geometry.h"

using namespace voltex;

namespace {

// A box [0,sx]x[0,sy]x[0,sz] in world units.
SliceBox make_box(glm::dvec3 size, glm::dvec3 origin = glm::dvec3(0.0)) {
    SliceBox b;
    b.unit_to_world = glm::scale(glm::translate(glm::dmat4(1.0), origin), size);
    return b;
}

// A point lies on the box surface if it is inside and touches one face.
bool on_box_face(const SliceVertex& v, glm::dvec3 size, double eps = 1e-4) {
    bool inside = true, face = false;
    for (int a = 0; a < 3; ++a) {
        inside = inside && v.pos[a] >= -eps && v.pos[a] <= size[a] + eps;
        face = face || std::abs(v.pos[a]) < eps || std::abs(v.pos[a] - size[a]) < eps;
    }
    return inside && face;
}

// Vertices in order around the centroid: the polygon is convex and every turn has the same
// sign when projected on the plane.
bool convex_in_order(const std::vector<SliceVertex>& p, glm::dvec3 n) {
    double sign = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        glm::dvec3 a(p[i].pos[0], p[i].pos[1], p[i].pos[2]);
        glm::dvec3 b(p[(i + 1) % p.size()].pos[0], p[(i + 1) % p.size()].pos[1], p[(i + 1) % p.size()].pos[2]);
        glm::dvec3 c(p[(i + 2) % p.size()].pos[0], p[(i + 2) % p.size()].pos[1], p[(i + 2) % p.size()].pos[2]);
        double turn = glm::dot(glm::cross(b - a, c - b), n);
        if (std::abs(turn) < 1e-12) return false;
        if (sign == 0) sign = turn;
        if (turn * sign < 0) return false;
    }
    return true;
}

}  // namespace

TEST(SliceGeometry, AxisAlignedPlaneGivesRectangleOnFaces) {
    glm::dvec3 size(4, 3, 2);
    auto box = make_box(size);
    auto poly = slice_polygon(box, glm::dvec3(0, 0, 1), 0.7);
    ASSERT_EQ(poly.size(), 4u);
    for (auto& v : poly) {
        EXPECT_TRUE(on_box_face(v, size));
        EXPECT_NEAR(v.pos[2], 0.7, 1e-6);
        EXPECT_NEAR(v.tex[2], 0.35, 1e-6);  // tex follows the unit-cube position
    }
    EXPECT_TRUE(convex_in_order(poly, {0, 0, 1}));
}

TEST(SliceGeometry, DiagonalPlanesGiveTrianglesAndHexagons) {
    glm::dvec3 size(1, 1, 1);
    auto box = make_box(size);
    glm::dvec3 n = glm::normalize(glm::dvec3(1, 1, 1));
    // Near a corner: a triangle. Through the centre: a regular hexagon.
    auto tri = slice_polygon(box, n, glm::dot(n, glm::dvec3(0.2, 0, 0)));
    ASSERT_EQ(tri.size(), 3u);
    auto hex = slice_polygon(box, n, glm::dot(n, glm::dvec3(0.5)));
    ASSERT_EQ(hex.size(), 6u);
    EXPECT_TRUE(convex_in_order(tri, n));
    EXPECT_TRUE(convex_in_order(hex, n));
    for (auto& v : hex) {
        EXPECT_TRUE(on_box_face(v, size));
        EXPECT_NEAR(glm::dot(n, glm::dvec3(v.pos[0], v.pos[1], v.pos[2])), glm::dot(n, glm::dvec3(0.5)), 1e-9);
    }
    // A plane past the box cuts nothing.
    EXPECT_TRUE(slice_polygon(box, n, 2.0).empty());
}

TEST(SliceGeometry, PentagonForAnObliquePlane) {
    auto box = make_box(glm::dvec3(1.0));
    glm::dvec3 n = glm::normalize(glm::dvec3(1, 0.5, 0.2));
    int counts[7] = {};
    for (double d = -0.1; d < 2; d += 0.01) counts[slice_polygon(box, n, d).size()]++;
    EXPECT_GT(counts[3], 0);
    EXPECT_GT(counts[4], 0);
    EXPECT_GT(counts[5], 0);
    EXPECT_EQ(counts[1] + counts[2], 0);
}

TEST(SliceGeometry, PlaneCountMatchesDepthOverStepAndOrderIsBackToFront) {
    glm::dvec3 size(32, 32, 32);
    auto box = make_box(size, glm::dvec3(-16.0));
    CameraParams p;
    p.azimuth_deg = 0;
    p.elevation_deg = 0;
    p.orthographic = true;
    Camera cam = make_orbit_camera(p, glm::dvec3(0.0), glm::length(size) / 2, 64, 64);
    for (double step : {1.0, 0.5, 0.25}) {
        SliceGeometry g = build_slice_geometry({box}, cam, glm::dvec3(0.0), step);
        EXPECT_EQ(g.planes, uint32_t(std::lround(32 / step))) << "step " << step;
        EXPECT_EQ(g.draws.size(), 1u);  // one box: consecutive ranges merged into one draw
        // Back to front: the depth of successive triangles never increases.
        double last = 1e300;
        for (std::size_t i = 0; i < g.vertices.size(); i += 3) {
            glm::dvec3 v(g.vertices[i].pos[0], g.vertices[i].pos[1], g.vertices[i].pos[2]);
            double depth = glm::dot(v - cam.eye, cam.forward);
            EXPECT_LE(depth, last + 1e-9);
            last = depth;
        }
    }
}

TEST(SliceGeometry, DiagonalViewPolygonsHaveThreeToSixVertices) {
    auto box = make_box(glm::dvec3(10, 20, 30), glm::dvec3(-5, -10, -15));
    CameraParams p;
    p.azimuth_deg = 45;
    p.elevation_deg = 35.264;
    Camera cam = make_orbit_camera(p, glm::dvec3(0.0), 20, 64, 64);
    SliceGeometry g = build_slice_geometry({box}, cam, glm::dvec3(0.0), 0.5);
    EXPECT_GT(g.planes, 50u);
    EXPECT_EQ(g.vertices.size() % 3, 0u);
    // Each polygon of n vertices becomes n-2 triangles: between 1 and 4 per plane.
    EXPECT_GE(g.vertices.size() / 3, g.planes);
    EXPECT_LE(g.vertices.size() / 3, 4 * g.planes);
}

TEST(SliceGeometry, TwoBoxesShareOnePlaneFamily) {
    auto a = make_box(glm::dvec3(8.0), glm::dvec3(-8, -4, -4));
    auto b = make_box(glm::dvec3(8.0), glm::dvec3(0, -4, -4));
    CameraParams p;
    p.azimuth_deg = 20;
    p.elevation_deg = 10;
    Camera cam = make_orbit_camera(p, glm::dvec3(0.0), 12, 64, 64);
    SliceGeometry g = build_slice_geometry({a, b}, cam, glm::dvec3(0.0), 0.5);
    // Every plane's depth is anchor + (k + 1/2) step, whichever box it cuts.
    for (const auto& v : g.vertices) {
        double d = glm::dot(cam.forward, glm::dvec3(v.pos[0], v.pos[1], v.pos[2]));
        double k = d / 0.5 - 0.5;
        EXPECT_NEAR(k, std::round(k), 1e-3);
    }
    // Interleaved in depth: draws alternate between the boxes.
    EXPECT_GT(g.draws.size(), 2u);
}

TEST(SliceGeometry, RefusesAbsurdSliceCounts) {
    auto box = make_box(glm::dvec3(100.0));
    CameraParams p;
    Camera cam = make_orbit_camera(p, glm::dvec3(50.0), 87, 16, 16);
    EXPECT_THROW(build_slice_geometry({box}, cam, glm::dvec3(50.0), 1e-6), std::exception);
}

TEST(Camera, DegenerateViewsStayFinite) {
    for (double el : {90.0, -90.0, 0.0}) {
        CameraParams p;
        p.elevation_deg = el;
        Camera c = make_orbit_camera(p, glm::dvec3(0.0), 1, 32, 32);
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) EXPECT_TRUE(std::isfinite(c.view_proj[i][j])) << "elevation " << el;
        Ray r = pixel_ray(c, 16, 16);
        EXPECT_NEAR(glm::dot(r.dir, c.forward), 1.0, 1e-3);
    }
    CameraParams bad;
    bad.zoom = 0;
    EXPECT_THROW(make_orbit_camera(bad, glm::dvec3(0.0), 1, 32, 32), std::exception);
}
