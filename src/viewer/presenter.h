// Presenter: the swapchain and what one frame on screen needs: a command buffer, a fence,
// semaphores, and the overlay render pass that draws the UI over the swapchain image.
//
// A frame: blit the picture on show (the viewer's display image, see progressive_renderer.h)
// to the swapchain image at equal size with nearest filtering (so the pixels are the
// renderer's, converted to 8 bits once), draw the overlay, (optionally) read the image back,
// present. Two frames in flight: draw() waits only for the frame before the previous one,
// so a volume render queued ahead of it never stalls the UI thread; a screenshot waits for
// its own frame.
#pragma once
#include <functional>
#include <optional>

#include "util/png_io.h"
#include "viewer/swapchain.h"

namespace voltex {

struct FrameRecipe {
    VkImage source = VK_NULL_HANDLE;               // the picture: TRANSFER_SRC_OPTIMAL, swapchain size
    // Optional: a second picture copied 1:1 into a rectangle over the first (the section pane).
    struct Inset {
        VkImage image = VK_NULL_HANDLE;  // TRANSFER_SRC_OPTIMAL
        VkExtent2D extent{0, 0};
        VkOffset2D at{0, 0};
    };
    std::optional<Inset> inset;
    std::function<void(VkCommandBuffer)> overlay;  // optional: draws inside the overlay pass
    bool read_back = false;                        // copy the finished swapchain image to the host
};

struct FrameResult {
    double frame_ms = 0;               // CPU time of draw(): waiting for a free frame, recording, submitting
    std::optional<Rgba8Image> picture;  // when read_back: exactly the presented bytes (RGBA order)
};

class Presenter {
public:
    Presenter(VulkanContext& ctx, VkSurfaceKHR surface, VkExtent2D extent);
    ~Presenter();
    Presenter(const Presenter&) = delete;
    Presenter& operator=(const Presenter&) = delete;

    VkExtent2D extent() const { return swapchain_.extent; }
    VkRenderPass overlay_pass() const { return overlay_pass_; }
    uint32_t image_count() const { return uint32_t(swapchain_.images.size()); }
    uint32_t min_image_count() const { return swapchain_.min_image_count; }

    // Throws voltex::Error if images of `format` cannot be blitted to the swapchain.
    void check_blit_source(VkFormat format) const;

    // The last acquire or present said OUT_OF_DATE or SUBOPTIMAL: recreate before drawing.
    bool stale() const { return stale_; }
    void recreate(VkExtent2D extent);  // extent must be non-zero

    // std::nullopt when the swapchain was out of date and nothing was drawn.
    std::optional<FrameResult> draw(const FrameRecipe& recipe);

private:
    void create_per_image_objects();

    VulkanContext& ctx_;
    VkSurfaceKHR surface_;
    Swapchain swapchain_;
    UniqueRenderPass overlay_pass_;
    std::vector<UniqueFramebuffer> framebuffers_;  // per swapchain image
    std::vector<UniqueSemaphore> rendered_;        // per swapchain image: present waits on it
    struct InFlight {
        UniqueSemaphore acquired;
        UniqueFence done;  // created signalled
        VkCommandBuffer cb = VK_NULL_HANDLE;
    };
    static constexpr uint32_t kFramesInFlight = 2;
    InFlight frames_[kFramesInFlight];
    uint32_t frame_ = 0;
    bool stale_ = false;
};

}  // namespace voltex
