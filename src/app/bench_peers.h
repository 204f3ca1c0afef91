// `voltex bench render --peers`: voltex against VTK's ray casters on the scene's first volume
// (bench_peers.cpp says how the run is made fair).
#pragma once
#include <cstdint>
#include <string>

#include "gpu/vulkan_context.h"
#include "scene/prepared_scene.h"
#include "util/worker_pool.h"

namespace voltex {

// Prints the tables; PNGs of each renderer's first timed frame go to `out_prefix` with a
// suffix; the VTK job's files go to `work_dir`. Returns CSV rows (renderer, frame, azimuth,
// frame_ms, three empty columns) in the layout of bench render's CSV.
std::string bench_peers(VulkanContext& ctx, const PreparedScene& base, WorkerPool& pool, uint32_t frames,
                        const std::string& out_prefix, const std::string& work_dir);

}  // namespace voltex
