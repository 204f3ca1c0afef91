// The speed-accuracy sweep behind `voltex tradeoff`: for one prepared scene, every setting
// that sets accuracy (encoder quality, encoding, slice spacing, render-target precision) is
// varied one axis at a time plus the combinations that matter, and each point is timed,
// costed in device memory and compared with the CPU reference renderer.
#pragma once
#include <string>
#include <vector>

#include "codec/texture_encoding.h"
#include "gpu/vulkan_context.h"
#include "render/renderer.h"
#include "scene/prepared_scene.h"
#include "util/colour_error.h"
#include "util/image_compare.h"

namespace voltex {

struct TradeoffConfig {
    Encoding encoding = Encoding::Bc3;
    Bc3Quality quality = Bc3Quality::Balanced;
    double spacing = 0.5;
    FramebufferFormat framebuffer = FramebufferFormat::Rgba16f;
    bool preintegrated = false;  // scalar encodings
    bool shading = false;        // scalar encodings
    uint32_t steps = RenderSpec{}.steps_per_slice;  // composite: steps a slice stands for
    bool operator==(const TradeoffConfig&) const = default;
};

struct TradeoffPoint {
    std::string dataset, axis;  // axis: which sweep added it ("quality", "spacing x encoding", ...)
    TradeoffConfig config;
    double encode_ms = 0;       // median over the repeats
    double frame_ms = 0;        // median of `frames` renders after a warm-up
    uint64_t device_bytes = 0;  // textures + render target (ledger)
    uint32_t slices = 0;
    ImageDiff error;            // against the CPU reference of its mode (shaded or not, classified or scalar)
    ColourError colour;         // bias and chroma over the foreground
    bool pareto_time = false, pareto_memory = false;
};

// The default sweep: BC3 quality; every encoding at spacing 0.5; spacing 2..0.125 for RGBA8,
// BC3 and BC4; pre-integration on and off against spacing for BC4; shading on and off for
// the scalar encodings; one to three steps a slice for pre-integrated BC4 at spacings 2 and
// 0.5; framebuffer precision at spacings 0.5 and 0.125.
std::vector<std::pair<std::string, TradeoffConfig>> default_sweep(FramebufferFormat target);

struct SweepOptions {
    int frames = 5;              // timed renders per point (median)
    int encode_repeats = 3;      // timed encodes per encoding (median)
    double reference_step = 0.05;  // voxels of the finest volume
    std::string image_dir;       // if set, each point's image is written there
};

std::vector<TradeoffPoint> run_sweep(VulkanContext& ctx, PreparedScene scene, const std::string& dataset,
                                     const std::vector<std::pair<std::string, TradeoffConfig>>& sweep,
                                     const SweepOptions& options, WorkerPool& pool);

// Marks the points on the Pareto fronts (lower frame time / memory, higher PSNR) per dataset.
void mark_pareto(std::vector<TradeoffPoint>& points);

std::string tradeoff_table(const std::vector<TradeoffPoint>& points);
std::string tradeoff_csv(const std::vector<TradeoffPoint>& points);

}  // namespace voltex
