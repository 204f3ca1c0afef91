// Textures streamed to the device as they are encoded (codec/texture_sink.h): each slab goes
// into a staging slot of a two-slot ring and is copied into its image while the encoder
// writes the next slab into the other slot. A headless render holds no encoded texture on
// the host this way (the 1024^3 CT's 512 MiB of bc4, for one), and the device's copies
// overlap the encode. Images are created as their textures begin and kept in the order their
// textures end; the viewer keeps host textures (it re-encodes and uploads in the background).
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "codec/texture_sink.h"
#include "gpu/gpu_resources.h"
#include "gpu/staging_ring.h"

namespace voltex {

class StreamedUpload final : public TextureSink {
public:
    explicit StreamedUpload(VulkanContext& ctx);
    ~StreamedUpload() override;  // waits for every copy in flight (the ring), then frees

    void begin(Encoding e, const std::array<uint32_t, 3>& dims, const std::string& purpose) override;
    uint8_t* room(uint32_t z0, uint32_t nz, std::size_t bytes) override;
    void put() override;
    void end() override;
    void drop() override;

    // The next finished image (in the order their textures ended), every copy into it done,
    // in SHADER_READ_ONLY_OPTIMAL. Throws voltex::Error if none is left.
    GpuImage take();
    std::size_t ready() const { return images_.size() - taken_; }

private:
    VulkanContext& ctx_;
    std::unique_ptr<StagingRing> ring_;
    struct Current {
        GpuImage image;
        std::array<uint32_t, 3> dims;
        std::string purpose;
    };
    std::optional<Current> current_;
    StagingRing::Slot slot_{};
    uint32_t z0_ = 0, nz_ = 0;
    std::vector<GpuImage> images_;
    std::size_t taken_ = 0;
};

}  // namespace voltex
