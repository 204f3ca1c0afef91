// What a scene costs in device memory under each texture encoding, from the driver's own
// VkMemoryRequirements of real VkImages, without rendering (`voltex memory`): the bricks
// the scene shows, as rgba8 and bc3 (pre-classified) and as r8, r16, bc4 and bc3-gradient
// (scalars, the TF in the shader).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "gpu/vulkan_context.h"
#include "scene/prepared_scene.h"

namespace voltex {

struct ImageCost {
    std::size_t volume = 0;
    std::size_t brick = 0;
    std::array<uint32_t, 3> dims{};
    uint64_t bytes = 0;
};

struct EncodingCost {
    std::string name;                  // an encoding's name
    bool renderable = true;            // every encoding renders now; kept for the report formats
    std::vector<ImageCost> images;
    std::vector<uint64_t> per_volume;  // texture bytes per volume
    uint64_t textures = 0, target = 0, total = 0;
    double ratio_to_rgba8 = 0;
    bool fits_budget = true, fits_heap = true;
};

struct VolumeBrickCounts {
    std::string path;
    std::size_t bricks = 0, skipped_empty = 0;
};

struct MemoryReport {
    std::string device;
    uint64_t heap = 0;
    std::optional<uint64_t> budget;
    std::vector<VolumeBrickCounts> volumes;
    std::vector<EncodingCost> encodings;
};

// `scene` needs its bricks planned (PrepareOptions::encode may be false). Encodings are
// names of encodings; anything else throws voltex::Error naming --encoding.
MemoryReport memory_report(VulkanContext& ctx, const PreparedScene& scene,
                           const std::vector<std::string>& encodings);

std::string memory_report_text(const MemoryReport& r, bool per_image);
std::string memory_report_json(const MemoryReport& r);
std::string memory_report_csv(const MemoryReport& r);

}  // namespace voltex
