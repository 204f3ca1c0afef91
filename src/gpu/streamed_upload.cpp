#include "gpu/streamed_upload.h"

#include <algorithm>

#include "gpu/texture_upload.h"

namespace voltex {

namespace {

// Slots no smaller than this: a slab of the slab encoders is at most 4 Mi voxels (16 MiB of
// rgba8) or one slice, so one size mostly serves a whole scene, and the ring is made again
// only for a larger slab.
constexpr VkDeviceSize kMinSlot = VkDeviceSize(16) << 20;

}  // namespace

StreamedUpload::StreamedUpload(VulkanContext& ctx) : ctx_(ctx) {}

StreamedUpload::~StreamedUpload() {
    // The ring's destructor waits for its copies; the images they write go after it.
    ring_.reset();
}

void StreamedUpload::begin(Encoding e, const std::array<uint32_t, 3>& dims, const std::string& purpose) {
    if (current_) throw Error("streamed upload: " + purpose + " begins before " + current_->purpose + " ended");
    check_sampled_3d(ctx_, e, dims);
    current_.emplace(Current{create_image(ctx_, volume_image_desc(e, dims), purpose, MemoryKind::VolumeTexture), dims,
                             purpose});
}

uint8_t* StreamedUpload::room(uint32_t z0, uint32_t nz, std::size_t bytes) {
    if (!current_) throw Error("streamed upload: a slab with no texture begun");
    if (!ring_ || ring_->slot_bytes() < bytes) {
        if (ring_) ring_->finish("the streamed upload before " + current_->purpose);
        ring_.reset();
        ring_ = std::make_unique<StagingRing>(ctx_, std::max<VkDeviceSize>(kMinSlot, bytes), 2, "streamed textures");
    }
    slot_ = ring_->acquire(bytes, current_->purpose);
    z0_ = z0, nz_ = nz;
    return static_cast<uint8_t*>(slot_.mapped);
}

void StreamedUpload::put() {
    if (!current_ || !ring_) throw Error("streamed upload: put() with no room given");
    const VkBuffer staging = slot_.buffer;
    const VkImage img = current_->image.image;
    const std::array<uint32_t, 3> dims = current_->dims;
    const uint32_t z0 = z0_, nz = nz_;
    ring_->submit(slot_, "the upload to " + current_->purpose,
                  [&](VkCommandBuffer cb) { record_slab_copy(cb, staging, img, dims, z0, nz); });
}

void StreamedUpload::end() {
    if (!current_) throw Error("streamed upload: end() with no texture begun");
    images_.push_back(std::move(current_->image));
    current_.reset();
}

void StreamedUpload::drop() {
    if (!current_) return;
    // Its copies may still be in flight: wait before the image goes.
    if (ring_) ring_->finish("the streamed upload to " + current_->purpose);
    current_.reset();
}

GpuImage StreamedUpload::take() {
    if (taken_ >= images_.size()) throw Error("streamed upload: no streamed image left to take");
    if (ring_) ring_->finish("the streamed upload");  // every copy into it done
    return std::move(images_[taken_++]);
}

}  // namespace voltex
