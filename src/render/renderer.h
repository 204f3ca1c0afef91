// Renderer: draws the view-aligned slices of a set of textured boxes (bricks of volumes)
// into an offscreen colour target, back to front, with fixed-function blending: "over" for
// compositing, MAX or ADD into an accumulation target for the projection blend modes, which
// a second pass then maps to colour. The headless renderer reads the target back; the
// viewer blits it to the swapchain, so both show the same pixels.
//
// The pieces: render_target (the images and their passes, readback), slice_pipelines (one
// pipeline per slice mode), tf_textures (a volume's TF tables), projection_resolve (the
// second pass), slice_geometry (the polygons); this file ties them into a frame.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "classify/scalar_window.h"
#include "codec/texture_encoding.h"
#include "gpu/gpu_resources.h"
#include "render/camera.h"
#include "render/render_modes.h"
#include "render/render_target.h"
#include "render/slice_geometry.h"
#include "render/tf_textures.h"
#include "util/png_io.h"

namespace voltex {

// What the renderer needs of one volume: the encoding decides the shader path; scalar
// encodings also need their TF tables (and, for a window/level, the window).
struct DrawVolume {
    Encoding encoding = Encoding::Rgba8;
    const TfTextures* tf = nullptr;  // scalar encodings; must outlive the renderer's use
    ScalarWindow window;
};

// One box to draw: a texture and where it sits in the world, and the volume it belongs to.
struct DrawBox {
    const GpuImage* texture = nullptr;
    SliceBox box;
    uint32_t volume = 0;  // index into the volumes given with the boxes
    // What holds every box of this texture (its brick), if not `box` itself: the renderer
    // orders textures by their hulls (render/slice_geometry.h, SliceGrouping).
    std::optional<SliceBox> hull;
};

struct RenderModes {
    BlendMode blend = BlendMode::Composite;
    Shading shading;
    bool preintegrated = true;
    std::optional<WindowLevel> window_level;  // projections, sections, caps: grayscale instead of the TF
    std::vector<ClipPlane> clip_planes;       // world space, applied to the slice polygons
    // Composite: each clip plane shows, where it cuts a scalar volume, the section there
    // (the TF's colour, opaque) in front of what it keeps, as `section` would draw it.
    bool cap_clip_planes = false;
    std::optional<ClipPlane> section;         // a section view: only this plane, drawn as a projection
    Compositing compositing;                  // composite blending only
    // Composite: the steps of `step` that one slice stands for, sampled and composited in
    // its shader (shaders/slice.frag, STEPS and SLABS), pre-integrated slabs or point samples
    // alike. The planes are `steps` apart; the slabs, and so the image inside the volume,
    // are those of one step a slice.
    uint32_t steps_per_slice = 8;
};

struct FrameInfo {
    uint32_t planes = 0, polygons = 0, draw_calls = 0;
    uint32_t steps_per_slice = 1;  // steps of the spacing each plane stands for (RenderModes)
    uint32_t mask_refreshes = 0;  // front to back: early-termination mask updates
    uint64_t fragments_passed = 0;  // slice fragments past the mask's stencil test (render() with counting on)
    double geometry_ms = 0;  // CPU time building slice polygons
    double gpu_ms = 0;       // submit to fence, headless only
};

class Renderer {
public:
    Renderer(VulkanContext& ctx, const TargetDesc& target);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    const TargetDesc& target() const { return target_; }
    VkImage target_image() const;

    // Replaces what is drawn (textures and tables must outlive the renderer's use of them).
    void set_scene(const std::vector<DrawVolume>& volumes, const std::vector<DrawBox>& boxes);
    // Throws voltex::Error for modes the scene's encodings cannot show (a projection of a
    // pre-classified texture).
    void set_modes(const RenderModes& modes);
    // Only the clip planes: they shape the slice polygons record() builds, so no device work
    // waits for this (the viewer turns a cut plane with the camera every frame).
    void set_clip_planes(std::vector<ClipPlane> planes);
    const RenderModes& modes() const;

    // Records the frame into `cb`. `step` is the slice spacing and `delta0` the opacity
    // reference length, both in world units. Leaves the target in TRANSFER_SRC_OPTIMAL.
    // The vertex buffer is written now, so the command buffer must be submitted before the
    // next record().
    FrameInfo record(VkCommandBuffer cb, const Camera& cam, glm::dvec3 scene_centre, double step, double delta0);

    // The same frame recorded in parts, for a viewer that must not hold the queue for a
    // whole frame: begin_frame() builds the slices and writes the vertex buffer (no part of
    // an earlier frame may still be pending), then record_parts() records the next `count`
    // parts into a command buffer, returning true with the last. A part front to back is
    // one segment between mask refreshes, so its passes open and close inside it; back to
    // front and the projections are one part. The parts, submitted in order, draw exactly
    // what record() draws.
    FrameInfo begin_frame(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0);
    bool record_parts(VkCommandBuffer cb, uint32_t count, FrameInfo& info);
    uint32_t parts_left() const;

    // Counts the slice fragments that pass the stencil test (all of them back to front) into
    // FrameInfo::fragments_passed: an occlusion query, render() only. Throws voltex::Error
    // where the device cannot count exactly (no occlusionQueryPrecise).
    void set_counting(bool on);

    // record() + submit + wait.
    FrameInfo render(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0);

    // Copies the target to the host and converts it to 8 bits per channel (round to nearest).
    Rgba8Image read_back();
    // Same, without the conversion: linear float RGBA as stored in the target.
    std::vector<float> read_back_float();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    TargetDesc target_;
};

}  // namespace voltex
