#include "render/renderer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <map>

#include <glm/gtc/type_ptr.hpp>

#include "gpu/render_pass.h"
#include "render/early_termination.h"
#include "render/projection_resolve.h"
#include "render/slice_pipelines.h"

namespace voltex {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The projection modes accumulate sums of many samples: float precision that blends.
VkFormat accumulation_format(VulkanContext& ctx) {
    VkFormatProperties p{};
    vkGetPhysicalDeviceFormatProperties(ctx.physical_device(), VK_FORMAT_R32G32B32A32_SFLOAT, &p);
    const VkFormatFeatureFlags need = VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT;
    return (p.optimalTilingFeatures & need) == need ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R16G16B16A16_SFLOAT;
}

}  // namespace

struct Renderer::Impl {
    VulkanContext& ctx;
    RenderTarget target;
    SlicePipelines pipelines;
    std::vector<DrawVolume> volumes;
    std::vector<DrawBox> boxes;
    std::vector<SliceMode> volume_modes;  // per volume, from the modes and its encoding
    RenderModes modes;
    std::optional<TfTextures> placeholder;  // bound where a volume has no TF tables
    UniqueDescriptorPool descriptor_pool;
    std::vector<VkDescriptorSet> sets;      // per texture
    std::vector<uint32_t> box_set;          // per box: its texture's set (its draw group)
    std::vector<SliceBox> set_hulls;        // per set: what holds its boxes
    GpuBuffer vertices;
    GpuBuffer frame_uniforms;  // SliceFrameUniforms, host visible, written by begin_frame
    std::optional<RenderTarget> accumulation;  // projection modes
    std::optional<ProjectionResolve> resolve;
    std::optional<EarlyTermination> early;     // composite, front to back
    bool counting = false;
    UniqueQueryPool queries;                   // occlusion, one per slice pass, when counting
    uint32_t query_capacity = 0, queries_used = 0;
    // The frame begin_frame() set up, recorded part by part.
    SliceGeometry frame;             // its vertices end with the caps'
    // The clip planes' caps, into frame.vertices: in front of what they keep, and behind it.
    std::vector<DrawRange> caps_front, caps_back;
    SlicePushConstants push{};
    uint32_t parts = 0, next_part = 0;
    uint32_t steps = 1;  // steps a slice stands for (update_modes)
    bool slabs = false;  // composite: slices stand for slabs cut to their boxes

    void ensure_queries(uint32_t n) {
        if (queries && query_capacity >= n) return;
        VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
        qi.queryType = VK_QUERY_TYPE_OCCLUSION;
        qi.queryCount = std::max<uint32_t>(n, 64);
        VkQueryPool pool = VK_NULL_HANDLE;
        vk_check(vkCreateQueryPool(ctx.device(), &qi, nullptr, &pool), "vkCreateQueryPool");
        queries = UniqueQueryPool(ctx.device(), pool);
        query_capacity = qi.queryCount;
    }
    // Brackets the slices of one pass with a query when counting.
    template <class Draw>
    void counted(VkCommandBuffer cb, Draw draw) {
        if (!counting) return draw();
        vkCmdBeginQuery(cb, queries, queries_used, VK_QUERY_CONTROL_PRECISE_BIT);
        draw();
        vkCmdEndQuery(cb, queries, queries_used++);
    }

    bool front_to_back() const {
        return uses_termination_mask(modes.blend, modes.section.has_value(), modes.compositing);
    }

    Impl(VulkanContext& c, const TargetDesc& t)
        : ctx(c),
          target(create_render_target(c, t.width, t.height, vk_format(t.format), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                      std::string("render target ") + framebuffer_name(t.format))),
          pipelines(c),
          frame_uniforms(create_buffer(c, sizeof(SliceFrameUniforms), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true,
                                       "slice clip planes", MemoryKind::Geometry)) {
        std::memset(frame_uniforms.mapped(), 0, sizeof(SliceFrameUniforms));
    }

    void ensure_vertex_capacity(VkDeviceSize bytes) {
        if (vertices.size >= bytes && vertices.buffer) return;
        VkDeviceSize size = 1 << 16;
        while (size < bytes) size *= 2;
        vertices = GpuBuffer{};
        vertices = create_buffer(ctx, size, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, true, "slice vertices",
                                 MemoryKind::Geometry);
    }

    const TfTextures& tables_of(const DrawVolume& v) {
        if (v.tf) return *v.tf;
        if (!placeholder) placeholder = create_tf_textures(ctx, "pre-classified volumes (unused)");
        return *placeholder;
    }

    void update_modes() {
        if (front_to_back() && !early) early.emplace(ctx, target);
        volume_modes.clear();
        for (const DrawVolume& v : volumes)
            volume_modes.push_back(slice_mode(v.encoding, modes.blend, modes.shading, modes.preintegrated));
        // Composite slices stand for slabs of several steps, pre-integrated or point-sampled
        // alike; the planes are the scene's, so every volume takes the same steps a slice.
        slabs = !modes.section && !volume_modes.empty() && modes.blend == BlendMode::Composite;
        steps = slabs ? std::max<uint32_t>(modes.steps_per_slice, 1) : 1;
        for (SliceMode& v : volume_modes) v.steps = int(steps), v.slabs = slabs;
        if (modes.blend == BlendMode::Composite || volumes.empty()) return;
        for (const DrawVolume& v : volumes)
            if (v.tf != volumes.front().tf || !(v.window == volumes.front().window))
                throw Error(std::string("--blend ") + blend_name(modes.blend) +
                            ": the scene's volumes need one TF and one scalar window to project together");
        if (!accumulation) {
            accumulation = create_render_target(ctx, target.width, target.height, accumulation_format(ctx),
                                                VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, "projection accumulation");
            resolve.emplace(ctx, *accumulation, target.pass);
        }
        resolve->set_table(tables_of(volumes.front()));
    }


    void write_sets() {
        sets.clear();
        box_set.clear();
        set_hulls.clear();
        descriptor_pool.reset();
        if (boxes.empty()) return;
        // One set per texture: the parts of a brick share it, and their draws.
        std::vector<uint32_t> owner;  // per set: the first box of its texture
        std::map<const GpuImage*, uint32_t> set_of;
        for (uint32_t i = 0; i < boxes.size(); ++i) {
            auto [it, added] = set_of.emplace(boxes[i].texture, uint32_t(owner.size()));
            if (added) owner.push_back(i);
            box_set.push_back(it->second);
        }
        const uint32_t n = uint32_t(owner.size());
        set_hulls.clear();
        for (uint32_t i : owner) set_hulls.push_back(boxes[i].hull.value_or(boxes[i].box));
        VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 3 * n},
                                         {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 2 * n}};
        VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        pi.maxSets = n;
        pi.poolSizeCount = 2;
        pi.pPoolSizes = sizes;
        VkDescriptorPool pool = VK_NULL_HANDLE;
        vk_check(vkCreateDescriptorPool(ctx.device(), &pi, nullptr, &pool), "vkCreateDescriptorPool");
        descriptor_pool = UniqueDescriptorPool(ctx.device(), pool);
        std::vector<VkDescriptorSetLayout> layouts(n, pipelines.set_layout());
        VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        ai.descriptorPool = pool;
        ai.descriptorSetCount = n;
        ai.pSetLayouts = layouts.data();
        sets.resize(n);
        vk_check(vkAllocateDescriptorSets(ctx.device(), &ai, sets.data()), "vkAllocateDescriptorSets");
        for (uint32_t i = 0; i < n; ++i) {
            const DrawBox& box = boxes[owner[i]];
            const TfTextures& tf = tables_of(volumes.at(box.volume));
            VkDescriptorImageInfo images[3] = {
                {pipelines.sampler(), box.texture->view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                {pipelines.sampler(), tf.table.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL},
                {pipelines.sampler(), tf.preint.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
            VkDescriptorBufferInfo ubos[2] = {{tf.uniforms.buffer, 0, sizeof(VolumeUniforms)},
                                              {frame_uniforms.buffer, 0, sizeof(SliceFrameUniforms)}};
            std::array<VkWriteDescriptorSet, 5> w{};
            for (uint32_t b = 0; b < 5; ++b) {
                w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
                w[b].dstSet = sets[i];
                w[b].dstBinding = b;
                w[b].descriptorCount = 1;
                w[b].descriptorType = b >= 3 ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
                if (b < 3) w[b].pImageInfo = &images[b];
                else w[b].pBufferInfo = &ubos[b - 3];
            }
            vkUpdateDescriptorSets(ctx.device(), uint32_t(w.size()), w.data(), 0, nullptr);
        }
    }

    void begin_pass(VkCommandBuffer cb, const RenderTarget& t, VkClearColorValue clear) {
        VkClearValue cv{};
        cv.color = clear;
        VkRenderPassBeginInfo rb{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
        rb.renderPass = t.pass;
        rb.framebuffer = t.framebuffer;
        rb.renderArea = {{0, 0}, {t.width, t.height}};
        rb.clearValueCount = 1;
        rb.pClearValues = &cv;
        vkCmdBeginRenderPass(cb, &rb, VK_SUBPASS_CONTENTS_INLINE);
        set_full_viewport(cb, t.width, t.height);
    }

    // The vertices [first, end) of the draws, in their order, into the pass that is open;
    // `as_caps`: as the clip planes' caps (scalar volumes only).
    void draw_slices(VkCommandBuffer cb, VkRenderPass pass, const std::vector<DrawRange>& draws,
                     const SlicePushConstants& base, FrameInfo& info, uint32_t first, uint32_t end, bool front_to_back,
                     bool as_caps = false) {
        if (draws.empty() || first >= end) return;
        VkDeviceSize offset = 0;
        VkBuffer vb = vertices.buffer;
        vkCmdBindVertexBuffers(cb, 0, 1, &vb, &offset);
        VkPipeline bound = VK_NULL_HANDLE;
        uint32_t bound_set = UINT32_MAX;
        for (const DrawRange& range : draws) {
            const uint32_t lo = std::max(range.first_vertex, first);
            const uint32_t hi = std::min(range.first_vertex + range.vertex_count, end);
            if (lo >= hi) continue;
            const DrawRange d{range.box, lo, hi - lo};
            SliceMode mode = volume_modes.at(boxes[d.box].volume);
            if (as_caps) {
                if (mode.source < 2) continue;  // pre-classified: no scalar to show
                mode = SliceMode{mode.source, false, 0, 4};
            }
            VkPipeline p = pipelines.get(mode, pass, front_to_back);
            if (p != bound) {
                vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
                vkCmdPushConstants(cb, pipelines.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                   sizeof(base), &base);
                bound = p;
            }
            if (box_set[d.box] != bound_set) {
                vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_GRAPHICS, pipelines.layout(), 0, 1,
                                        &sets[box_set[d.box]], 0, nullptr);
                const VkExtent3D e = boxes[d.box].texture->desc.extent;
                const float texel[4] = {1.0f / float(e.width), 1.0f / float(e.height), 1.0f / float(e.depth),
                                        base.texel[3]};
                vkCmdPushConstants(cb, pipelines.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                                   offsetof(SlicePushConstants, texel), sizeof(texel), texel);
                if (as_caps) {
                    // The window/level in this volume's texture units, as the projection resolve has it.
                    float window[4] = {0, 0, 0, 0};
                    if (const std::optional<WindowLevel>& wl = modes.window_level) {
                        const ScalarWindow& w = volumes.at(boxes[d.box].volume).window;
                        window[0] = float((wl->centre - wl->width / 2 - w.lo) / w.width());
                        window[1] = float(w.width() / wl->width);
                        window[2] = 1;
                    }
                    vkCmdPushConstants(cb, pipelines.layout(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                                       offsetof(SlicePushConstants, window), sizeof(window), window);
                }
                bound_set = box_set[d.box];
            }
            vkCmdDraw(cb, d.vertex_count, 1, d.first_vertex, 0);
            ++info.draw_calls;
        }
    }
};

Renderer::Renderer(VulkanContext& ctx, const TargetDesc& target) : target_(target) {
    if (target.width == 0 || target.height == 0 || target.width > 16384 || target.height > 16384)
        throw Error("--width/--height: image size must be 1 to 16384 pixels, got " + std::to_string(target.width) +
                    "x" + std::to_string(target.height));
    impl_ = std::make_unique<Impl>(ctx, target);
}

Renderer::~Renderer() {
    if (impl_) vkDeviceWaitIdle(impl_->ctx.device());
}

VkImage Renderer::target_image() const { return impl_->target.image.image; }

void Renderer::set_scene(const std::vector<DrawVolume>& volumes, const std::vector<DrawBox>& boxes) {
    Impl& m = *impl_;
    vkDeviceWaitIdle(m.ctx.device());
    for (const DrawBox& b : boxes)
        if (b.volume >= volumes.size()) throw Error("renderer: a box names volume " + std::to_string(b.volume));
    m.volumes = volumes;
    m.boxes = boxes;
    m.update_modes();
    m.write_sets();
}

void Renderer::set_modes(const RenderModes& modes) {
    Impl& m = *impl_;
    vkDeviceWaitIdle(m.ctx.device());
    m.modes = modes;
    m.update_modes();
}

const RenderModes& Renderer::modes() const { return impl_->modes; }

void Renderer::set_counting(bool on) {
    Impl& m = *impl_;
    if (on) {
        VkPhysicalDeviceFeatures f{};
        vkGetPhysicalDeviceFeatures(m.ctx.physical_device(), &f);
        if (!f.occlusionQueryPrecise)
            throw Error("device " + m.ctx.device_name() + " has no precise occlusion queries");
    }
    m.counting = on;
}

void Renderer::set_clip_planes(std::vector<ClipPlane> planes) { impl_->modes.clip_planes = std::move(planes); }

FrameInfo Renderer::begin_frame(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0) {
    Impl& m = *impl_;
    FrameInfo info;
    auto t0 = std::chrono::steady_clock::now();
    std::vector<SliceBox> slice_boxes;
    slice_boxes.reserve(m.boxes.size());
    for (auto& b : m.boxes) slice_boxes.push_back(b.box);
    const bool f2b = m.front_to_back();
    if (f2b && !m.early) m.early.emplace(m.ctx, m.target);
    // The clip planes cut each slab in the shader, where the geometry cuts the polygons.
    auto* fu = static_cast<SliceFrameUniforms*>(m.frame_uniforms.mapped());
    std::memset(fu, 0, sizeof(SliceFrameUniforms));
    const int clips = int(std::min<std::size_t>(m.modes.clip_planes.size(), kMaxClipPlanes));
    for (int i = 0; i < clips; ++i)
        for (int c = 0; c < 4; ++c) fu->clip_planes[i][c] = float(m.modes.clip_planes[std::size_t(i)][c]);
    for (SliceMode& v : m.volume_modes) v.clips = m.slabs ? clips : 0;  // the pipelines' CLIPS
    // Segments between mask refreshes fall on plane numbers (multiples of `every`), not on
    // counts of planes drawn, so that leaving out boxes (empty cells, bricks) moves none and
    // changes no pixel.
    SliceGrouping grouping;
    grouping.groups = m.box_set;
    grouping.hulls = m.set_hulls;
    // `every` counts steps, so that a mask refresh comes after the same depth at any steps a slice.
    if (f2b && m.modes.compositing.eps > 0)
        grouping.segment_planes = std::max<uint32_t>(m.modes.compositing.every / m.steps, 1);
    grouping.slabs = m.slabs;
    if (m.modes.section)
        m.frame = build_section_geometry(slice_boxes, *m.modes.section, m.modes.clip_planes);
    else
        build_slice_geometry(m.frame, slice_boxes, cam, scene_centre, step * m.steps, m.modes.clip_planes,
                             f2b ? SliceOrder::FrontToBack : SliceOrder::BackToFront, grouping);
    // The caps: each clip plane's section through the boxes, a hair inside what it keeps so
    // that it clips nothing of itself, its vertices after the slices'. Seen from the side the
    // plane cuts away, every ray enters what it keeps at the plane: the cap is in front of
    // all of it. Seen from the kept side, every ray leaves there: the cap is behind.
    m.caps_front.clear();
    m.caps_back.clear();
    if (m.modes.cap_clip_planes && !m.modes.section && m.modes.blend == BlendMode::Composite) {
        for (const ClipPlane& plane : m.modes.clip_planes) {
            const glm::dvec3 n(plane);
            const bool entering = cam.orthographic ? glm::dot(n, cam.forward) > 0 : glm::dot(n, cam.eye) + plane.w < 0;
            ClipPlane inside = plane;
            inside.w -= 1e-4 * delta0;
            SliceGeometry cap = build_section_geometry(slice_boxes, inside, m.modes.clip_planes);
            const uint32_t base = uint32_t(m.frame.vertices.size());
            m.frame.vertices.insert(m.frame.vertices.end(), cap.vertices.begin(), cap.vertices.end());
            for (const DrawRange& d : cap.draws)
                (entering ? m.caps_front : m.caps_back).push_back({d.box, d.first_vertex + base, d.vertex_count});
        }
    }
    const SliceGeometry& geo = m.frame;
    info.planes = geo.planes;
    info.steps_per_slice = m.steps;
    info.polygons = geo.polygons;
    if (!geo.vertices.empty()) {
        VkDeviceSize bytes = geo.vertices.size() * sizeof(SliceVertex);
        m.ensure_vertex_capacity(bytes);
        std::memcpy(m.vertices.mapped(), geo.vertices.data(), bytes);
    }
    info.geometry_ms = ms_since(t0);

    SlicePushConstants& pc = m.push;
    pc = {};
    glm::mat4 vp(cam.view_proj);
    std::memcpy(pc.view_proj, glm::value_ptr(vp), sizeof(pc.view_proj));
    pc.eye_exponent[0] = float(cam.eye.x), pc.eye_exponent[1] = float(cam.eye.y), pc.eye_exponent[2] = float(cam.eye.z);
    pc.eye_exponent[3] = float(step / delta0);
    pc.forward_ortho[0] = float(cam.forward.x), pc.forward_ortho[1] = float(cam.forward.y);
    pc.forward_ortho[2] = float(cam.forward.z), pc.forward_ortho[3] = cam.orthographic ? 1.0f : 0.0f;
    pc.texel[3] = float(0.5 * step * m.steps);  // half a slice, world units along the view axis

    m.queries_used = 0;
    m.next_part = 0;
    // Front to back, a part is one segment: its pass opens and closes inside it. Back to
    // front and the projections are one pass, so one part.
    m.parts = f2b ? std::max<uint32_t>(uint32_t(geo.segment_starts.size()), 2) - 1 : 1;
    return info;
}

uint32_t Renderer::parts_left() const { return impl_->parts - impl_->next_part; }

bool Renderer::record_parts(VkCommandBuffer cb, uint32_t count, FrameInfo& info) {
    Impl& m = *impl_;
    const SliceGeometry& geo = m.frame;
    const SlicePushConstants& pc = m.push;
    const glm::vec3 bg = target_.background;
    const uint32_t all = uint32_t(geo.vertices.size());
    if (m.next_part == 0 && m.counting) {
        m.ensure_queries(m.parts);
        vkCmdResetQueryPool(cb, m.queries, 0, m.parts);
    }
    const uint32_t end = std::min(m.parts, m.next_part + std::max<uint32_t>(count, 1));
    if (m.front_to_back()) {
        // Slices under the picture, nearest first; every `every` planes the mask stops the
        // rays that are opaque (eps 0: none stop).
        for (uint32_t seg = m.next_part; seg < end; ++seg) {
            m.early->begin(cb, seg == 0);
            if (seg == 0) m.draw_slices(cb, m.early->slice_pass(), m.caps_front, pc, info, 0, UINT32_MAX, true, true);
            if (seg + 1 < geo.segment_starts.size())
                m.counted(cb, [&] {
                    m.draw_slices(cb, m.early->slice_pass(), geo.draws, pc, info, geo.segment_starts[seg],
                                  geo.segment_starts[seg + 1], true);
                });
            if (seg + 1 == m.parts)
                m.draw_slices(cb, m.early->slice_pass(), m.caps_back, pc, info, 0, UINT32_MAX, true, true);
            if (seg + 1 < m.parts) {
                m.early->refresh_mask(cb, float(1.0 - m.modes.compositing.eps));
                ++info.mask_refreshes;
            }
        }
        m.next_part = end;
        if (m.next_part == m.parts) m.early->finish(cb, bg);
        return m.next_part == m.parts;
    }
    m.next_part = m.parts;
    if (m.modes.blend == BlendMode::Composite || m.volumes.empty()) {
        m.begin_pass(cb, m.target, {{bg.r, bg.g, bg.b, 1.0f}});
        m.draw_slices(cb, m.target.pass, m.caps_back, pc, info, 0, UINT32_MAX, false, true);  // farthest: first
        m.counted(cb, [&] { m.draw_slices(cb, m.target.pass, geo.draws, pc, info, 0, all, false); });
        m.draw_slices(cb, m.target.pass, m.caps_front, pc, info, 0, UINT32_MAX, false, true);
        vkCmdEndRenderPass(cb);
        return true;
    }
    m.begin_pass(cb, *m.accumulation, {{0, 0, 0, 0}});
    m.counted(cb, [&] { m.draw_slices(cb, m.accumulation->pass, geo.draws, pc, info, 0, all, false); });
    vkCmdEndRenderPass(cb);
    m.begin_pass(cb, m.target, {{bg.r, bg.g, bg.b, 1.0f}});
    m.resolve->record(cb, m.target.width, m.target.height, m.modes.blend, bg, m.modes.window_level,
                      m.volumes.front().window);
    vkCmdEndRenderPass(cb);
    return true;
}

FrameInfo Renderer::record(VkCommandBuffer cb, const Camera& cam, glm::dvec3 scene_centre, double step, double delta0) {
    FrameInfo info = begin_frame(cam, scene_centre, step, delta0);
    record_parts(cb, parts_left(), info);
    return info;
}

FrameInfo Renderer::render(const Camera& cam, glm::dvec3 scene_centre, double step, double delta0) {
    FrameInfo info;
    auto t0 = std::chrono::steady_clock::now();
    impl_->ctx.submit_and_wait("the frame", [&](VkCommandBuffer cb) { info = record(cb, cam, scene_centre, step, delta0); });
    info.gpu_ms = ms_since(t0) - info.geometry_ms;
    Impl& m = *impl_;
    if (m.counting && m.queries_used > 0) {
        std::vector<uint64_t> counts(m.queries_used);
        vk_check(vkGetQueryPoolResults(m.ctx.device(), m.queries, 0, m.queries_used, counts.size() * sizeof(uint64_t),
                                       counts.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
                 "vkGetQueryPoolResults");
        for (uint64_t c : counts) info.fragments_passed += c;
    }
    return info;
}

std::vector<float> Renderer::read_back_float() { return voltex::read_back_float(impl_->ctx, impl_->target, target_.format); }

Rgba8Image Renderer::read_back() { return to_rgba8(read_back_float(), target_.width, target_.height); }

}  // namespace voltex
