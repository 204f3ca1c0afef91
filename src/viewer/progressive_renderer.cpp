#include "viewer/progressive_renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "render/camera.h"

namespace voltex {
namespace {

constexpr double kMinDraftScale = 1.0 / 8, kMinDraftSide = 96;

}  // namespace

const char* quality_name(Quality q) {
    switch (q) {
        case Quality::Draft: return "draft";
        case Quality::Refined: return "refined";
        case Quality::Full: return "full";
    }
    return "?";
}

uint32_t steps_for_spacing(uint32_t steps, double view_spacing, double spacing) {
    if (!(spacing > view_spacing)) return std::max(steps, 1u);
    const double n = std::floor(double(steps) * view_spacing / spacing + 1e-9);
    return uint32_t(std::clamp(n, 1.0, double(std::max(steps, 1u))));
}

std::vector<ClipPlane> view_clip_planes(const FrameView& view, const Camera& cam) {
    std::vector<ClipPlane> planes = view.scene_planes;
    if (view.cut && planes.size() < kMaxClipPlanes)
        planes.push_back(ClipPlane(cam.forward, -glm::dot(cam.forward, view.centre)));
    return planes;
}

ProgressiveRenderer::ProgressiveRenderer(VulkanContext& ctx, VkExtent2D extent, FramebufferFormat format,
                                         glm::vec3 background, const RenderModes& modes,
                                         std::function<void(double step)> before_step)
    : ctx_(ctx), extent_(extent), format_(format), background_(background), modes_(modes),
      before_step_(std::move(before_step)) {
    const VkFormat vf = vk_format(format);
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), vf, &fp);
    // A draft is stretched to the window: smoothly where the format filters, else nearest.
    linear_blit_ = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) != 0;

    full_ = std::make_unique<Renderer>(ctx, TargetDesc{extent.width, extent.height, format, background});
    full_->set_modes(modes);

    ImageDesc d;
    d.format = vf;
    d.extent = {extent.width, extent.height, 1};
    // SAMPLED only because create_image makes a view of every image.
    d.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_SAMPLED_BIT;
    display_ = create_image(ctx, d, "viewer display image", MemoryKind::RenderTarget);
    ctx.submit_and_wait("clearing the display image", [&](VkCommandBuffer cb) {
        transition_image(cb, display_.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_TRANSFER_WRITE_BIT);
        VkClearColorValue c{{background.r, background.g, background.b, 1.0f}};
        VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        vkCmdClearColorImage(cb, display_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &c, 1, &range);
        transition_image(cb, display_.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                         VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
    });

    for (Slot& s : slots_) {
        s.cb = allocate_command_buffer(ctx.device(), ctx.command_pool());
        s.fence = make_fence(ctx.device());
    }
}

ProgressiveRenderer::~ProgressiveRenderer() {
    wait_idle();
    for (Slot& s : slots_)
        if (s.cb) vkFreeCommandBuffers(ctx_.device(), ctx_.command_pool(), 1, &s.cb);
}

void ProgressiveRenderer::wait_idle() {
    for (Slot& s : slots_) {
        if (!s.busy) continue;
        VkFence f = s.fence;
        vk_check(vkWaitForFences(ctx_.device(), 1, &f, VK_TRUE, UINT64_MAX), "vkWaitForFences");
    }
    // What finished is collected by the next poll(); its bookkeeping stays consistent.
}

void ProgressiveRenderer::set_scene(const std::vector<DrawVolume>& volumes, const std::vector<DrawBox>& boxes) {
    wait_idle();
    volumes_ = volumes;
    boxes_ = boxes;
    full_->set_scene(volumes, boxes);
    if (draft_) draft_->set_scene(volumes, boxes);
    // A step that had begun drew the old boxes' geometry: draw it again with the new ones.
    if (job_) job_->begun = false;
}

void ProgressiveRenderer::set_modes(const RenderModes& modes) {
    wait_idle();
    modes_ = modes;
    full_->set_modes(modes);
    if (draft_) draft_->set_modes(modes);
    if (job_) job_->begun = false;
}

VkExtent2D ProgressiveRenderer::draft_extent() const {
    auto side = [&](uint32_t n) { return std::max<uint32_t>(1, uint32_t(std::lround(n * draft_scale_))); };
    return {side(extent_.width), side(extent_.height)};
}

Renderer& ProgressiveRenderer::renderer_for(Quality q) {
    if (q != Quality::Draft || draft_scale_ >= 1) return *full_;
    const VkExtent2D e = draft_extent();
    if (!draft_ || draft_->target().width != e.width || draft_->target().height != e.height) {
        draft_.reset();
        draft_frames_ = 0;
        draft_ = std::make_unique<Renderer>(ctx_, TargetDesc{e.width, e.height, format_, background_});
        draft_->set_modes(modes_);
        draft_->set_scene(volumes_, boxes_);
    }
    return *draft_;
}

std::optional<Quality> ProgressiveRenderer::running() const {
    if (!job_) return std::nullopt;
    return job_->steps[job_->step].quality;
}

void ProgressiveRenderer::start(std::vector<StepSpec> steps, const FrameView& view, uint64_t serial) {
    if (steps.empty()) return;
    const std::optional<Job>& current = next_ ? next_ : job_;
    if (current)
        cancelled_.push_back({current->serial, current->steps[current->step].quality, current->progress.parts,
                              current->begun ? current->renderer->parts_left() : 0});
    Job j;
    j.steps = std::move(steps);
    j.view = view;
    j.serial = serial;
    // Parts of the old job may still be in flight on the renderer this one needs, and its
    // vertex buffer must not change under them: the new job begins once they are done.
    job_.reset();
    next_ = std::move(j);
}

double ProgressiveRenderer::begin_step(double now) {
    Job& j = *job_;
    const StepSpec& s = j.steps[j.step];
    const double step_world = s.spacing * j.view.delta0;
    // Tables every renderer reads may change here: nothing may be in flight, and nothing
    // is (a step begins only once the one before it, or the old job, has completed). Their
    // rebuild is not the step's render time.
    const auto t0 = std::chrono::steady_clock::now();
    if (before_step_) before_step_(step_world);
    now += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Renderer& r = renderer_for(s.quality);
    if (j.view.spacing > 0) {
        RenderModes m = modes_;
        m.steps_per_slice = steps_for_spacing(modes_.steps_per_slice, j.view.spacing, s.spacing);
        if (r.modes().steps_per_slice != m.steps_per_slice) r.set_modes(m);  // nothing is in flight (above)
    }
    const TargetDesc& t = r.target();
    const Camera cam = make_orbit_camera(j.view.camera, j.view.centre, j.view.radius, t.width, t.height);
    r.set_clip_planes(view_clip_planes(j.view, cam));
    j.progress = {};
    j.progress.quality = s.quality;
    j.progress.width = t.width;
    j.progress.height = t.height;
    j.progress.spacing = s.spacing;
    j.progress.serial = j.serial;
    j.progress.started_at = now;
    j.progress.info = r.begin_frame(cam, j.view.centre, step_world, j.view.delta0);
    j.renderer = &r;
    j.begun = true;
    return now;
}

void ProgressiveRenderer::copy_to_display(VkCommandBuffer cb, Renderer& r) {
    const TargetDesc& t = r.target();
    const VkImage dst = display_.image;
    // Earlier presents read the display image; this write comes after them in the queue.
    transition_image(cb, dst, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_ACCESS_TRANSFER_WRITE_BIT);
    // The target was left in TRANSFER_SRC_OPTIMAL by the frame's last pass.
    if (t.width == extent_.width && t.height == extent_.height) {
        VkImageCopy copy{};
        copy.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.dstSubresource = copy.srcSubresource;
        copy.extent = {t.width, t.height, 1};
        vkCmdCopyImage(cb, r.target_image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
    } else {
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstSubresource = blit.srcSubresource;
        blit.srcOffsets[1] = {int32_t(t.width), int32_t(t.height), 1};
        blit.dstOffsets[1] = {int32_t(extent_.width), int32_t(extent_.height), 1};
        vkCmdBlitImage(cb, r.target_image(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, dst,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                       linear_blit_ ? VK_FILTER_LINEAR : VK_FILTER_NEAREST);
    }
    transition_image(cb, dst, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                     VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                     VK_ACCESS_TRANSFER_READ_BIT);
}

void ProgressiveRenderer::submit_part(double now) {
    Job& j = *job_;
    const Quality q = j.steps[j.step].quality;
    Renderer& r = *j.renderer;
    Slot* slot = slots_[0].busy ? &slots_[1] : &slots_[0];
    // Parts of about kPartTargetMs: segments by what this quality's last parts measured.
    const double per = ms_per_segment_[int(q)];
    const uint32_t segments = per > 0 ? uint32_t(std::clamp(kPartTargetMs / per, 1.0, 1e6)) : 1;

    vk_check(vkResetCommandBuffer(slot->cb, 0), "vkResetCommandBuffer");
    begin_one_time_commands(slot->cb);
    const uint32_t before = r.parts_left();
    const bool last = r.record_parts(slot->cb, segments, j.progress.info);
    if (last) copy_to_display(slot->cb, r);
    vk_check(vkEndCommandBuffer(slot->cb), "vkEndCommandBuffer");

    VkFence fence = slot->fence;
    vk_check(vkResetFences(ctx_.device(), 1, &fence), "vkResetFences");
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &slot->cb;
    vk_check(vkQueueSubmit(ctx_.queue(), 1, &si, fence), "vkQueueSubmit");
    slot->busy = true;
    slot->last_of_step = last;
    slot->segments = before - r.parts_left();
    slot->submitted_at = now;
    slot->renderer = &r;
    ++in_flight_;
    ++j.progress.parts;
}

void ProgressiveRenderer::adapt_draft(double ms) {
    // Only well outside the target, so the draft target is not made again every frame.
    if (ms < kDraftTargetMs * 1.3 && (ms > kDraftTargetMs * 0.5 || draft_scale_ >= 1)) return;
    // A step of at most 1.5x: one slow draft (the first one compiles its pipelines) must not
    // drop the resolution to nothing. Drafts keep at least kMinDraftSide pixels a side.
    const double want = std::sqrt(kDraftTargetMs / std::max(ms, 1.0));
    double s = draft_scale_ * std::clamp(want, 1 / 1.5, 1.5);
    const double floor = std::min(1.0, kMinDraftSide / double(std::max<uint32_t>(std::min(extent_.width, extent_.height), 1)));
    s = std::clamp(std::round(s * 16) / 16, std::max(kMinDraftScale, floor), 1.0);
    draft_scale_ = s;
}

std::vector<StepDone> ProgressiveRenderer::poll(double now) {
    std::vector<StepDone> done;
    // Parts complete in submission order; collect the oldest first.
    for (;;) {
        Slot* oldest = nullptr;
        for (Slot& s : slots_)
            if (s.busy && (!oldest || s.submitted_at < oldest->submitted_at)) oldest = &s;
        if (!oldest || vkGetFenceStatus(ctx_.device(), oldest->fence) != VK_SUCCESS) break;
        oldest->busy = false;
        --in_flight_;
        // The part ran from when it was submitted or the one before it finished, whichever
        // came later.
        const double ms = (now - std::max(oldest->submitted_at, last_completion_)) * 1000;
        last_completion_ = now;
        if (job_ && job_->begun && oldest->renderer == job_->renderer) {
            const Quality q = job_->steps[job_->step].quality;
            if (oldest->segments > 0) {
                const double per = ms / oldest->segments;
                double& avg = ms_per_segment_[int(q)];
                avg = avg > 0 ? 0.7 * avg + 0.3 * per : per;
            }
            if (oldest->last_of_step) {
                StepDone d = job_->progress;
                d.finished_at = now;
                d.ms = (now - d.started_at) * 1000;
                done.push_back(d);
                // A renderer's first frame also compiles its pipelines: not what drafts cost.
                if (q == Quality::Draft && draft_frames_++ > 0) adapt_draft(d.ms);
                job_->begun = false;
                if (++job_->step == job_->steps.size()) job_.reset();
            }
        }
    }
    if (next_ && in_flight_ == 0) {
        job_ = std::move(next_);
        next_.reset();
    }
    while (job_ && in_flight_ < 2) {
        if (!job_->begun) {
            if (in_flight_ > 0) break;  // the step before must complete first
            now = begin_step(now);
        }
        if (job_->renderer->parts_left() == 0) break;  // the last part is in flight
        submit_part(now);
    }
    return done;
}

std::vector<JobCancelled> ProgressiveRenderer::take_cancelled() {
    std::vector<JobCancelled> out;
    out.swap(cancelled_);
    return out;
}

}  // namespace voltex
