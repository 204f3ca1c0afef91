// Micro-benchmark of the slice geometry a frame needs for many boxes (Google Benchmark): the
// case of fine empty-space skipping, 10,922 boxes of 8^3 voxels (every third cell of a 256^3
// volume) sliced every half voxel, 284,000 polygons. Fresh: a new SliceGeometry each frame,
// as the renderer did; reused: one SliceGeometry sliced into frame after frame, as it does
// (timed after its first frame, which grows it).
//
//   build/voltex_microbench --benchmark_filter=SliceGeometry
#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_transform.hpp>

#include "render/camera.h"
#include "render/slice_geometry.h"

namespace {

std::vector<voltex::SliceBox> cell_boxes() {
    std::vector<voltex::SliceBox> boxes;
    const int n = 32;
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                if ((x + y + z) % 3) continue;
                voltex::SliceBox b;
                b.unit_to_world =
                    glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(x, y, z) * 8.0 - 128.0), glm::dvec3(8.0));
                b.tex_min = glm::vec3(x, y, z) / float(n);
                b.tex_max = glm::vec3(x + 1, y + 1, z + 1) / float(n);
                boxes.push_back(b);
            }
    return boxes;
}

voltex::Camera camera() {
    voltex::CameraParams p;
    p.azimuth_deg = 30;
    p.elevation_deg = 20;
    return voltex::make_orbit_camera(p, glm::dvec3(0), 222.0, 512, 512);
}

void BM_SliceGeometryFresh(benchmark::State& state) {
    const auto boxes = cell_boxes();
    const voltex::Camera cam = camera();
    for (auto _ : state)
        benchmark::DoNotOptimize(voltex::build_slice_geometry(boxes, cam, glm::dvec3(0), 0.5, {},
                                                              voltex::SliceOrder::FrontToBack, {}));
}
BENCHMARK(BM_SliceGeometryFresh)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_SliceGeometryReused(benchmark::State& state) {
    const auto boxes = cell_boxes();
    const voltex::Camera cam = camera();
    voltex::SliceGeometry g;
    voltex::build_slice_geometry(g, boxes, cam, glm::dvec3(0), 0.5, {}, voltex::SliceOrder::FrontToBack, {});  // first frame
    for (auto _ : state) {
        voltex::build_slice_geometry(g, boxes, cam, glm::dvec3(0), 0.5, {}, voltex::SliceOrder::FrontToBack, {});
        benchmark::DoNotOptimize(g.vertices.data());
    }
}
BENCHMARK(BM_SliceGeometryReused)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
