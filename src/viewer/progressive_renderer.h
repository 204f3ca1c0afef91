// ProgressiveRenderer: the viewer's volume pictures, rendered without holding up its loop.
//
// A picture is a *job*: a short ladder of steps, each a whole frame at one quality:
//   draft    reduced resolution (adapted so that a draft takes about kDraftTargetMs) and
//            the coarse spacing; what the viewer shows while the camera or a TF moves;
//   refined  the window's resolution at the coarse spacing;
//   full     the window's resolution at the chosen spacing: the pixels `voltex render` gives.
// A step's frame is recorded in parts (Renderer::record_parts) of about kPartTargetMs of
// GPU time, at most two in flight, so a UI frame queued behind them waits for two parts at
// most, and a newer job takes over between parts (the old job's parts in flight finish,
// the rest are never recorded). The last part of a step also copies its picture into the
// display image, which is what the presenter shows: the screen always holds the last step
// that finished, never a half-drawn one.
//
// Nothing here waits for the device on the frame path: parts are polled with
// vkGetFenceStatus; only set_scene(), a size change and destruction wait.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "render/renderer.h"

namespace voltex {

enum class Quality : uint8_t { Draft, Refined, Full };
const char* quality_name(Quality q);

// A draft should take about this long (ms, from its first part's submission to its last
// part's completion); the draft resolution follows what drafts measure.
constexpr double kDraftTargetMs = 70;
constexpr double kPartTargetMs = 25;

struct StepSpec {
    Quality quality = Quality::Full;
    double spacing = 0.5;  // voxels
};

// What every step of a job draws: the camera and what the viewer cuts away.
struct FrameView {
    CameraParams camera;
    glm::dvec3 centre{0.0};
    double radius = 1;
    double delta0 = 1;                    // world units of a voxel (spacing x delta0 = step)
    std::vector<ClipPlane> scene_planes;  // the scene's own
    bool cut = false;                     // and a plane through the centre facing the camera
    // The view's own slice spacing (voxels; 0: none). A coarser step takes fewer steps a
    // slice (steps_for_spacing), so its slices lie no further apart than the view's.
    double spacing = 0;
};

// Steps a slice for a step at `spacing` of a view at `view_spacing` whose slices stand for
// `steps` steps: as many as keep the slices no further apart than the view's, at least 1.
// Its slabs then reach no further past the occupancy boxes than the view's (draw_boxes).
uint32_t steps_for_spacing(uint32_t steps, double view_spacing, double spacing);

// The planes a view cuts with: the scene's, and with `cut` one through `centre` facing the
// camera, keeping what lies beyond it (the plane `voltex render --clip-plane` takes).
std::vector<ClipPlane> view_clip_planes(const FrameView& view, const Camera& cam);

struct StepDone {
    Quality quality = Quality::Full;
    uint32_t width = 0, height = 0;
    double spacing = 0;     // voxels
    double ms = 0;          // first part submitted -> last part seen complete
    double started_at = 0;  // the caller's clock (seconds), as given to poll()
    double finished_at = 0;
    uint32_t parts = 0;
    FrameInfo info;
    uint64_t serial = 0;    // of the job
};

struct JobCancelled {
    uint64_t serial = 0;
    Quality quality = Quality::Full;  // the step it was in
    uint32_t parts_done = 0, parts_left = 0;
};

class ProgressiveRenderer {
public:
    // `before_step(step)` runs before every step, with nothing of this renderer in flight
    // (the viewer brings its pre-integration tables to the step's slice step there).
    ProgressiveRenderer(VulkanContext& ctx, VkExtent2D extent, FramebufferFormat format, glm::vec3 background,
                        const RenderModes& modes, std::function<void(double step)> before_step);
    ~ProgressiveRenderer();
    ProgressiveRenderer(const ProgressiveRenderer&) = delete;
    ProgressiveRenderer& operator=(const ProgressiveRenderer&) = delete;

    VkExtent2D extent() const { return extent_; }
    FramebufferFormat format() const { return format_; }
    // TRANSFER_SRC_OPTIMAL between the submissions this class makes; the background until
    // the first step finishes.
    VkImage display_image() const { return display_.image; }

    // These wait until nothing of this renderer is in flight.
    void set_scene(const std::vector<DrawVolume>& volumes, const std::vector<DrawBox>& boxes);
    void set_modes(const RenderModes& modes);
    void wait_idle();

    // Starts a job; the current one stops at its next part boundary.
    void start(std::vector<StepSpec> steps, const FrameView& view, uint64_t serial);
    bool busy() const { return job_.has_value() || in_flight_ > 0; }
    std::optional<Quality> running() const;  // the step the current job is in
    uint64_t running_serial() const { return job_ ? job_->serial : 0; }

    // Collects finished parts and submits the next ones; never blocks. `now` is the
    // caller's clock in seconds. Returns the steps that finished during this call.
    std::vector<StepDone> poll(double now);
    // Jobs replaced before their last step finished, since the last call.
    std::vector<JobCancelled> take_cancelled();

private:
    struct Job {
        std::vector<StepSpec> steps;
        FrameView view;
        uint64_t serial = 0;
        std::size_t step = 0;
        bool begun = false;  // the current step's begin_frame() has run
        Renderer* renderer = nullptr;  // the current step's, once begun
        StepDone progress;
    };
    struct Slot {
        VkCommandBuffer cb = VK_NULL_HANDLE;
        UniqueFence fence;
        bool busy = false;
        bool last_of_step = false;
        uint32_t segments = 0;
        double submitted_at = 0;
        Renderer* renderer = nullptr;
    };

    Renderer& renderer_for(Quality q);
    VkExtent2D draft_extent() const;
    double begin_step(double now);  // returns `now` after before_step
    void submit_part(double now);
    void copy_to_display(VkCommandBuffer cb, Renderer& r);
    void adapt_draft(double ms);

    VulkanContext& ctx_;
    VkExtent2D extent_;
    FramebufferFormat format_;
    glm::vec3 background_;
    RenderModes modes_;
    std::function<void(double)> before_step_;
    std::vector<DrawVolume> volumes_;
    std::vector<DrawBox> boxes_;
    std::unique_ptr<Renderer> full_, draft_;
    double draft_scale_ = 0.5;  // linear, of the window's size
    uint32_t draft_frames_ = 0;  // drafts the current draft renderer has finished
    bool linear_blit_ = false;
    GpuImage display_;
    Slot slots_[2];
    uint32_t in_flight_ = 0;
    std::optional<Job> job_, next_;  // next_: waits for the parts in flight to finish
    std::vector<JobCancelled> cancelled_;
    double ms_per_segment_[3] = {0, 0, 0};  // per quality: what sizes the parts
    double last_completion_ = 0;
};

}  // namespace voltex
