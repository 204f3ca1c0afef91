#include "viewer/viewer_app.h"

#include <algorithm>
#include <cstdio>
#include <iostream>

#include <GLFW/glfw3.h>

#include "util/png_io.h"
#include "util/statistics.h"
#include "viewer/imgui_layer.h"
#include "viewer/presenter.h"
#include "viewer/swapchain.h"
#include "viewer/tf_edit.h"
#include "viewer/viewer_script.h"
#include "viewer/viewer_ui.h"

namespace voltex {
namespace {

constexpr double kMinSpacing = 1.0 / 64, kMaxSpacing = 16;
constexpr double kRefineAboveMs = 1800;

ViewerApp& app_of(GLFWwindow* w) { return *static_cast<ViewerApp*>(glfwGetWindowUserPointer(w)); }

// GLFW reports the cursor in window coordinates; on scaled (HiDPI) displays the framebuffer
// has more pixels than that, and the camera works in framebuffer pixels.
glm::dvec2 framebuffer_pixels(GLFWwindow* w, double x, double y) {
    int ww = 0, wh = 0, fw = 0, fh = 0;
    glfwGetWindowSize(w, &ww, &wh);
    glfwGetFramebufferSize(w, &fw, &fh);
    if (ww <= 0 || wh <= 0) return {x, y};
    return {x * fw / ww, y * fh / wh};
}

bool same(VkExtent2D a, VkExtent2D b) { return a.width == b.width && a.height == b.height; }

}  // namespace

ViewerApp::ViewerApp(const ViewerOptions& options) : options_(options) {
    const Scene& scene = options.scene;
    // A typo in the script fails now, before anything slow.
    if (!options.script_path.empty()) script_ = std::make_unique<ScriptRunner>(load_script(options.script_path));
    ContextOptions co;
    co.validation = options.validation;
    co.device = scene.render.device;
    co.instance_extensions = glfw_.required_instance_extensions();
    co.swapchain = true;
    ctx_ = std::make_unique<VulkanContext>(co);
    pool_ = std::make_unique<WorkerPool>(scene.render.threads);  // the scene's first prepare, at full speed
    ui_pool_ = std::make_unique<WorkerPool>(1);

    std::cout << "view: preparing " << scene.volumes.size() << " volume(s) on " << pool_->thread_count()
              << " threads ..." << std::endl;
    if (scene.render.blend != BlendMode::Composite)
        throw Error("view: --blend " + std::string(blend_name(scene.render.blend)) +
                    " is for `voltex render`; the viewer composites");
    scene_ = load_viewer_scene(*ctx_, scene, *pool_);
    camera_.home = camera_.params = scene.camera;
    spacing_ = scene.render.spacing;
    const FramebufferChoice fc = target_format(*ctx_, scene_.prepared);
    framebuffer_ = fc.format;
    framebuffer_reason_ = fc.reason;
    ui_visible_ = options.show_ui;
    caps_ = scene.render.cap_clip_planes;

    // The window opens only now, so that it never sits unresponsive while volumes load.
    window_ = std::make_unique<Window>(scene.render.width, scene.render.height, "voltex - " + scene.source);
    surface_ = std::make_unique<Surface>(ctx_->instance(), window_->get());
    if (!queue_can_present(*ctx_, surface_->get()))
        throw Error("view: the graphics queue family of '" + ctx_->device_name() +
                    "' cannot present to this window; voltex needs one family that does both");
    VkExtent2D extent = surface_extent(ctx_->physical_device(), surface_->get(), window_->framebuffer_size());
    if (extent.width == 0 || extent.height == 0) extent = {scene.render.width, scene.render.height};
    presenter_ = std::make_unique<Presenter>(*ctx_, surface_->get(), extent);
    install_callbacks();  // before ImGui's backend, which chains to them
    imgui_ = std::make_unique<ImGuiLayer>(*ctx_, window_->get(), *presenter_);

    std::vector<const PreparedVolume*> volumes;
    for (const PreparedVolume& v : scene_.prepared.volumes) volumes.push_back(&v);
    // Re-encodes give way to rendering: their threads run at a lower priority.
    pool_ = std::make_unique<WorkerPool>(scene.render.threads, true);
    encoder_ = std::make_unique<BackgroundEncoder>(std::move(volumes), scene_.options, *pool_,
                                                   [] { glfwPostEmptyEvent(); });
    if (options.frames > 0) {
        request_frames(options.frames);
        quit_after_frames_ = !script_;
    }
}

ViewerApp::~ViewerApp() { shutdown_gpu(); }

void ViewerApp::shutdown_gpu() {
    // Threads and GPU objects go before the context; the order matters for validation.
    script_.reset();
    encoder_.reset();
    uploads_.clear();  // each waits for its copy
    if (ctx_) vkDeviceWaitIdle(ctx_->device());
    imgui_.reset();
    pane_renderer_.reset();
    renderer_.reset();
    presenter_.reset();
    scene_.gpu.volumes.clear();
    surface_.reset();
}

void ViewerApp::install_callbacks() {
    GLFWwindow* w = window_->get();
    glfwSetWindowUserPointer(w, this);
    glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
        ViewerApp& app = app_of(win);
        app.input_seen();
        if (action != GLFW_PRESS || (app.ui_visible_ && ImGuiLayer::wants_keyboard())) return;
        app.key(key);
    });
    glfwSetCharCallback(w, [](GLFWwindow* win, unsigned codepoint) {
        ViewerApp& app = app_of(win);
        app.input_seen();
        if (app.ui_visible_ && ImGuiLayer::wants_keyboard()) return;  // typing into a UI field
        app.typed(codepoint);
    });
    glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int mods) {
        ViewerApp& app = app_of(win);
        app.input_seen();
        double x = 0, y = 0;
        glfwGetCursorPos(win, &x, &y);
        // A press on the UI belongs to the UI; a release always ends a drag.
        if (action == GLFW_PRESS && app.ui_visible_ && ImGuiLayer::wants_mouse()) return;
        glm::dvec2 p = framebuffer_pixels(win, x, y);
        app.mouse_button(button, action == GLFW_PRESS, mods, p.x, p.y);
    });
    glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) {
        ViewerApp& app = app_of(win);
        app.input_seen();
        glm::dvec2 p = framebuffer_pixels(win, x, y);
        app.mouse_move(p.x, p.y);
    });
    glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) {
        ViewerApp& app = app_of(win);
        app.input_seen();
        if (app.ui_visible_ && ImGuiLayer::wants_mouse()) return;
        app.scroll(dy);
    });
    glfwSetFramebufferSizeCallback(w, [](GLFWwindow* win, int, int) { app_of(win).redraw_ui(); });
    glfwSetWindowRefreshCallback(w, [](GLFWwindow* win) { app_of(win).redraw_ui(); });
}

// --- input ----------------------------------------------------------------------------------

void ViewerApp::typed(unsigned codepoint) {
    switch (codepoint) {
        case 'e': case 'E': next_encoding(); break;
        case '+': case '=': set_spacing(spacing_ * 2); break;  // '=' is '+' without shift on many layouts
        case '-': set_spacing(spacing_ / 2); break;
        case 'f': case 'F': set_framebuffer(FramebufferFormat((int(framebuffer_) + 1) % 3)); break;
        case 't': case 'T': next_preset(selected_); break;
        case 's': case 'S': request_screenshot("voltex-view-" + std::to_string(++screenshot_count_) + ".png"); break;
        case 'h': case 'H': set_help_visible(!help_visible_); break;
        case 'u': case 'U': set_ui_visible(!ui_visible_); break;
        case 'r': case 'R': reset_camera(); break;
        case 'c': case 'C': set_cut(!cut_); break;
        case 'p': case 'P': next_pane(); break;
        case 'k': case 'K': set_caps(!caps_); break;
        case 'g': case 'G': set_grayscale(!grayscale_); break;
        case 'q': case 'Q': quit(); break;
        default: break;
    }
}

void ViewerApp::set_cut(bool on) {
    cut_ = on;
    invalidate("cut");
}

RenderModes ViewerApp::view_modes() const {
    RenderModes m = render_modes(scene_.prepared.scene.render);
    m.steps_per_slice = steps_per_slice_at(scene_.prepared.scene.render.steps_per_slice, spacing_);
    m.cap_clip_planes = caps_;
    if (grayscale_ && !m.window_level && volume_count() > 0) {
        // The span of the selected volume's TF points, in data units.
        const PreparedVolume& v = volume(selected_);
        const TransferFunction& tf = volume_state(selected_).tf;
        const TfWindow w = tf_window(tf);
        double lo = w.level - w.width / 2.0, hi = w.level + w.width / 2.0;
        if (tf.space == TransferFunction::Space::Normalized) {
            lo = v.range.min + lo * (v.range.max - v.range.min);
            hi = v.range.min + hi * (v.range.max - v.range.min);
        }
        m.window_level = WindowLevel{(lo + hi) / 2, std::max(hi - lo, 1e-6)};
    }
    return m;
}

void ViewerApp::set_caps(bool on) {
    caps_ = on;
    if (renderer_) renderer_->set_modes(view_modes());
    invalidate("caps");
}

void ViewerApp::set_grayscale(bool on) {
    grayscale_ = on;
    if (renderer_) renderer_->set_modes(view_modes());
    pane_renderer_.reset();  // ensure_pane() makes it again with the new modes
    pane_shown_ = false;
    invalidate("grayscale");
}

void ViewerApp::key(int glfw_key) {
    if (glfw_key == GLFW_KEY_F1) set_help_visible(!help_visible_);
    if (glfw_key == GLFW_KEY_ESCAPE) quit();
}

void ViewerApp::mouse_button(int glfw_button, bool pressed, int mods, double x, double y) {
    if (pressed) {
        begin_drag(camera_, drag_mode_for(glfw_button, (mods & GLFW_MOD_SHIFT) != 0), x, y);
    } else if (camera_.mode != DragMode::None) {
        end_drag(camera_);
    }
}

void ViewerApp::mouse_move(double x, double y) {
    if (camera_.mode == DragMode::None || !presenter_) return;
    VkExtent2D e = presenter_->extent();
    Camera cam = make_orbit_camera(camera_.params, scene_.prepared.centre, scene_.prepared.radius, e.width, e.height);
    if (drag_to(camera_, x, y, cam, scene_.prepared.radius)) moved("drag");
}

void ViewerApp::scroll(double clicks) {
    if (scroll_zoom(camera_, clicks)) moved("scroll");
}

void ViewerApp::moved(const char* cause) {
    interactive_ = true;
    last_motion_ = glfwGetTime();
    invalidate(cause);
}

void ViewerApp::invalidate(const char* cause) {
    scene_dirty_ = true;
    log_.event(glfwGetTime(), cause, ++view_serial_);
}

// --- camera, volumes, settings --------------------------------------------------------------

void ViewerApp::set_camera(const CameraParams& p) {
    make_orbit_camera(p, scene_.prepared.centre, scene_.prepared.radius, 1, 1);  // throws for values that make no image
    camera_.params = p;
    invalidate("camera");
}

void ViewerApp::reset_camera() {
    reset_view(camera_);
    interactive_ = false;
    invalidate("reset");
}

void ViewerApp::select_volume(std::size_t i) {
    if (i < volume_count()) selected_ = i;
    editor_ = {};
    redraw_ui();
}

void ViewerApp::submit_encode(std::size_t i, const TransferFunction& tf, Encoding e) {
    const PreparedVolume& v = volume(i);
    encoder_->submit({i, {e, v.textures.quality, tf}});
}

void ViewerApp::set_tf(std::size_t i, const TransferFunction& tf) {
    const PreparedVolume& v = volume(i);
    if (!v.editable())
        throw Error("view: volume " + std::to_string(i) + " is a pre-classified KTX2 texture: its TF and encoding are baked in");
    ViewerVolumeState& st = scene_.state.at(i);
    st.tf = tf;
    if (tf_edit_cost(scene_, i, tf, st.wanted) == TfEditCost::TablesOnly) {
        wait_for_renders();  // parts in flight read the tables
        apply_tf_tables(*ctx_, scene_, i, tf);
        if (renderer_) update_renderer_scene();  // bricks the TF shows may have changed
        note_.clear();
        moved("tf");  // drafts while the TF is being edited
    } else {
        if (is_scalar(st.wanted) && st.wanted == v.textures.encoding)
            note_ = "re-encoding volume " + std::to_string(i) + ": the TF shows values outside its scalar window";
        submit_encode(i, tf, st.wanted);
    }
    redraw_ui();
}

void ViewerApp::next_preset(std::size_t i) {
    if (!volume(i).editable()) return;
    const std::vector<std::string> presets = preset_names();
    const std::string& now = scene_.state.at(i).tf.name;
    auto it = std::find(presets.begin(), presets.end(), now);
    std::size_t next = it == presets.end() ? 0 : std::size_t(it - presets.begin() + 1) % presets.size();
    TransferFunction tf = load_transfer_function(presets[next]);
    tf.name = presets[next];
    set_tf(i, tf);
}

void ViewerApp::set_visible(std::size_t i, bool visible) {
    scene_.state.at(i).visible = visible;
    if (renderer_) update_renderer_scene();
    invalidate("visible");
}

void ViewerApp::set_crop(std::size_t i, std::optional<VoxelBox> box) {
    const PreparedVolume& v = volume(i);
    if (box)
        for (int a = 0; a < 3; ++a)
            if (box->lo[a] >= box->hi[a] || box->hi[a] > v.dims[a])
                throw Error("view: crop of volume " + std::to_string(i) + " on axis " + "xyz"[a] + ": " +
                            std::to_string(box->lo[a]) + ":" + std::to_string(box->hi[a]) +
                            " is empty or beyond its " + std::to_string(v.dims[a]) + " voxels");
    scene_.state.at(i).crop = box;
    if (renderer_) update_renderer_scene();
    moved("crop");  // drafts while a face is dragged
}

void ViewerApp::set_spacing(double voxels) {
    spacing_ = std::clamp(voxels, kMinSpacing, kMaxSpacing);
    if (renderer_) {
        renderer_->set_modes(view_modes());  // the steps a slice follow the spacing
        update_renderer_scene();             // the slabs' reach past the boxes changed
    }
    invalidate("spacing");
}

void ViewerApp::set_framebuffer(FramebufferFormat f) {
    framebuffer_ = f;  // ensure_renderer() makes the new target before the next frame
    framebuffer_reason_ = std::string(framebuffer_name(f)) + " (asked for)";
    invalidate("framebuffer");
}

Encoding ViewerApp::encoding() const {
    return scene_.state.empty() ? Encoding::Bc4 : scene_.state.at(selected_).wanted;
}

void ViewerApp::set_encoding(std::size_t i, Encoding e) {
    if (!volume(i).editable()) return;
    ViewerVolumeState& st = scene_.state.at(i);
    st.wanted = e;
    submit_encode(i, st.tf, e);
    redraw_ui();
}

void ViewerApp::set_encoding(Encoding e) {
    for (std::size_t i = 0; i < volume_count(); ++i) set_encoding(i, e);
}

void ViewerApp::next_encoding() {
    auto it = std::find(kAllEncodings.begin(), kAllEncodings.end(), encoding());
    set_encoding(kAllEncodings[std::size_t(it - kAllEncodings.begin() + 1) % kAllEncodings.size()]);
}

void ViewerApp::set_ui_visible(bool v) {
    ui_visible_ = v;
    redraw_ui();
}

void ViewerApp::set_help_visible(bool v) {
    help_visible_ = v;
    redraw_ui();
}

// --- window ---------------------------------------------------------------------------------

void ViewerApp::resize_window(uint32_t width, uint32_t height) {
    glfwSetWindowSize(window_->get(), int(width), int(height));
    redraw_ui();
}

void ViewerApp::minimise() { glfwIconifyWindow(window_->get()); }

void ViewerApp::restore() {
    glfwRestoreWindow(window_->get());
    redraw_ui();
}

void ViewerApp::pretend_minimised(bool on) {
    pretend_minimised_ = on;
    redraw_ui();
}

bool ViewerApp::minimised() const {
    VkExtent2D fb = window_->framebuffer_size();
    return pretend_minimised_ || fb.width == 0 || fb.height == 0 ||
           glfwGetWindowAttrib(window_->get(), GLFW_ICONIFIED) == GLFW_TRUE;
}

VkExtent2D ViewerApp::window_size() const { return window_->framebuffer_size(); }

VkExtent2D ViewerApp::drawn_size() const { return presenter_ ? presenter_->extent() : VkExtent2D{0, 0}; }

// --- frames, screenshots, encodes -----------------------------------------------------------

void ViewerApp::request_screenshot(const std::string& path) {
    screenshot_ = path;
    // ImGui lays out a window that has just appeared on its first frame and draws it from
    // the second; two frames first, so the picture shows the UI as it settles.
    screenshot_warmup_ = 2;
    if (interactive_) {
        interactive_ = false;  // a screenshot shows the full setting, not a draft
        scene_dirty_ = true;
    }
    redraw_ui(1);
}

void ViewerApp::request_frames(uint32_t n) {
    frames_left_ = n;
    frame_times_.clear();
    scene_dirty_ = true;
}

bool ViewerApp::full_shown() const {
    const bool pane_pending = pane_renderer_ && (pane_dirty_ || pane_renderer_->busy() || !pane_shown_);
    return view_shown() && stats_.quality == Quality::Full && !(renderer_ && renderer_->busy()) && !pane_pending;
}

void ViewerApp::set_pane(std::optional<int> axis) {
    if (axis && (*axis < 0 || *axis > 2)) throw Error("view: the section pane's axis must be 0, 1 or 2");
    pane_axis_ = axis;
    pane_note_.clear();
    pane_renderer_.reset();  // ensure_pane() makes the one for this axis
    pane_shown_ = false;
    pane_dirty_ = axis.has_value();
    redraw_ui();
}

void ViewerApp::next_pane() { set_pane(!pane_axis_ ? std::optional<int>(0) : *pane_axis_ < 2 ? std::optional<int>(*pane_axis_ + 1) : std::nullopt); }

SectionSpec ViewerApp::pane_section() const { return SectionSpec{*pane_axis_, 0.0, {}}; }

void ViewerApp::wait_for_renders() {
    if (renderer_) renderer_->wait_idle();
    if (pane_renderer_) pane_renderer_->wait_idle();
}

std::optional<VkRect2D> ViewerApp::pane_rect() const {
    if (!pane_axis_ || !presenter_) return std::nullopt;
    const VkExtent2D e = presenter_->extent();
    const uint32_t side = std::min(e.width, e.height) / 3, margin = 8;
    if (side < 32) return std::nullopt;  // a window too small to hold it
    return VkRect2D{{int32_t(e.width - side - margin), int32_t(e.height - side - margin)}, {side, side}};
}

void ViewerApp::ensure_pane() {
    const std::optional<VkRect2D> rect = pane_rect();
    if (!rect) {
        pane_renderer_.reset();
        return;
    }
    if (pane_renderer_ && same(pane_renderer_->extent(), rect->extent) && pane_renderer_->format() == framebuffer_)
        return;
    pane_renderer_.reset();
    const PreparedScene& ps = scene_.prepared;
    const RenderSpec& r = ps.scene.render;
    // The modes `voltex render --section` draws with: the plane's scalars through the TF
    // (or the grayscale window).
    RenderModes m = view_modes();
    m.cap_clip_planes = false;
    m.section = section_plane(pane_section(), ps.centre);
    m.blend = BlendMode::Mip;
    try {
        pane_renderer_ = std::make_unique<ProgressiveRenderer>(*ctx_, rect->extent, framebuffer_, r.background, m,
                                                               [](double) {});
        pane_renderer_->set_scene(draw_volumes(ps, scene_.gpu), visible_boxes(scene_, true));
    } catch (const Error& e) {
        // Pre-classified textures have no scalars to show; several volumes need one TF.
        pane_note_ = std::string("section pane: ") + e.what();
        pane_renderer_.reset();
        pane_axis_.reset();
        return;
    }
    pane_dirty_ = true;
    pane_shown_ = false;
}

bool ViewerApp::encodes_idle() const { return !encoder_->status().busy && uploads_.empty(); }

EncodeStatus ViewerApp::encode_status() const { return encoder_->status(); }

std::map<Encoding, uint64_t> ViewerApp::texture_bytes() const { return texture_bytes_by_encoding(scene_); }

uint64_t ViewerApp::texture_bytes_if(std::size_t volume, Encoding e) const {
    const auto& as = scene_.state.at(volume).device_bytes_as;
    auto it = as.find(e);
    return it == as.end() ? 0 : it->second;
}

std::string ViewerApp::device_name() const { return ctx_->device_name(); }

// --- the loop -------------------------------------------------------------------------------

int ViewerApp::run() {
    while (!quit_ && !glfwWindowShouldClose(window_->get())) {
        wait_for_events();
        collect_encodes();
        if (script_) script_->step(*this, glfwGetTime());
        update_motion();
        if (quit_ || !ensure_swapchain()) continue;
        ensure_renderer();
        ensure_pane();
        schedule(glfwGetTime());
        collect_renders(glfwGetTime());
        const bool progress_due = ui_visible_ && !encodes_idle() && glfwGetTime() - last_progress_frame_ > 0.1;
        if (fresh_picture_ || ui_frames_ > 0 || progress_due) present();
    }
    shutdown_gpu();
    if (!options_.stats_path.empty()) {
        log_.write(options_.stats_path, ctx_->device_name(), kDraftTargetMs);
        std::cout << "view: stats " << options_.stats_path << std::endl;
    }
    if (ctx_->validation_enabled() && ctx_->validation_message_count() > 0) {
        std::cerr << "voltex: " << ctx_->validation_message_count() << " Vulkan validation message(s)\n";
        return 3;
    }
    return 0;
}

void ViewerApp::wait_for_events() {
    // Minimised, nothing is drawn: sleep until an event (a finished encode posts one).
    const bool drawable = !minimised();
    const bool rendering = renderer_ && renderer_->busy();
    const bool now = drawable && (fresh_picture_ || ui_frames_ > 0 || (scene_dirty_ && !rendering));
    const bool soon = (script_ && !script_->finished()) || (drawable && (interactive_ || !encodes_idle()));
    if (now)
        glfwPollEvents();
    else if (drawable && rendering)
        glfwWaitEventsTimeout(0.002);  // parts finish without an event: look again soon
    else if (soon)
        glfwWaitEventsTimeout(0.02);
    else
        glfwWaitEvents();  // nothing changes until an event: no frames, no CPU
}

void ViewerApp::collect_encodes() {
    bool installed = false;
    for (EncodeResult& r : encoder_->take_finished()) {
        // A newer encode of a volume replaces its upload still in flight.
        std::erase_if(uploads_, [&](const PendingVolumeUpload& u) { return u.volume == r.volume; });
        if (std::optional<PendingVolumeUpload> up = start_volume_upload(*ctx_, scene_, r.volume, r.textures)) {
            uploads_.push_back(std::move(*up));
            continue;
        }
        // No room for the old and the new textures together: the old go first (upload_volume
        // waits for the device), and the loop waits for this upload.
        upload_volume(*ctx_, scene_, r.volume, std::move(r.textures));
        installed = true;
    }
    for (auto it = uploads_.begin(); it != uploads_.end();) {
        if (!it->done()) {
            ++it;
            continue;
        }
        wait_for_renders();  // their parts in flight read the old images
        finish_volume_upload(*ctx_, scene_, std::move(*it));
        it = uploads_.erase(it);
        installed = true;
    }
    if (!installed) return;
    if (encodes_idle()) note_.clear();
    if (renderer_) update_renderer_scene();
    scene_dirty_ = true;
    redraw_ui();
}

void ViewerApp::update_motion() {
    if (interactive_ && glfwGetTime() - last_motion_ > kMotionSettleSeconds) {
        interactive_ = false;
        scene_dirty_ = true;  // refine to the chosen setting
        redraw_ui();
    }
}

bool ViewerApp::ensure_swapchain() {
    if (minimised()) return false;  // 0x0 framebuffer: nothing to draw on, wait
    VkExtent2D want = surface_extent(ctx_->physical_device(), surface_->get(), window_->framebuffer_size());
    if (want.width == 0 || want.height == 0) return false;
    if (presenter_->stale() || !same(want, presenter_->extent())) {
        const uint32_t old_min = presenter_->min_image_count();
        presenter_->recreate(want);
        if (presenter_->min_image_count() != old_min) imgui_->set_min_image_count(presenter_->min_image_count());
        redraw_ui();
    }
    return true;
}

void ViewerApp::write_tables(double step) {
    if (pane_renderer_) pane_renderer_->wait_idle();  // it reads the same tables
    const PreparedScene& ps = scene_.prepared;
    if (ps.scene.render.preintegrated) write_preintegration(*ctx_, scene_.gpu, ps, step, *ui_pool_);
}

void ViewerApp::ensure_renderer() {
    const VkExtent2D e = presenter_->extent();
    if (renderer_ && same(renderer_->extent(), e) && renderer_->format() == framebuffer_) return;
    presenter_->check_blit_source(vk_format(framebuffer_));
    renderer_.reset();  // its targets go before the new ones are allocated
    const RenderSpec& r = scene_.prepared.scene.render;
    renderer_ = std::make_unique<ProgressiveRenderer>(*ctx_, e, framebuffer_, r.background, view_modes(),
                                                      [this](double step) { write_tables(step); });
    update_renderer_scene();
    scene_dirty_ = true;
    shown_serial_ = 0;  // the display image holds nothing yet
}

void ViewerApp::schedule(double now) {
    const PreparedScene& ps = scene_.prepared;
    if (pane_renderer_ && pane_dirty_ && !pane_renderer_->busy()) {
        // The camera `voltex render --section` aims straight at a named section.
        CameraParams cam = ps.scene.camera;
        aim_at_section(pane_section(), cam);
        pane_renderer_->start({{Quality::Full, spacing_}},
                              FrameView{cam, ps.centre, ps.radius, ps.delta0, ps.scene.render.clip_planes, false,
                                        spacing_},
                              ++pane_serial_);
        pane_dirty_ = false;
    }
    if (!scene_dirty_) return;
    // A draft in progress finishes first: while the view moves a newer one would be
    // replaced again before it showed anything, and once it stops, the draft of the latest
    // view is the first step of the refinement anyway. Refinement gives way at once.
    const std::optional<Quality> running = renderer_->running();
    if (running == Quality::Draft && (interactive_ || renderer_->running_serial() == view_serial_)) return;
    const double coarse = draft_spacing(spacing_);
    std::vector<StepSpec> steps;
    if (frames_left_ > 0) {
        steps = {{Quality::Full, spacing_}};  // --frames / `frames N`: full frames, timed
    } else if (interactive_) {
        steps = {{Quality::Draft, coarse}};
    } else {
        // Refinement, cheapest first, only where the full picture takes long enough that
        // showing something earlier matters.
        const bool slow = last_full_ms_ < 0 || last_full_ms_ > 3 * kDraftTargetMs;
        if (slow && shown_serial_ != view_serial_) steps.push_back({Quality::Draft, coarse});
        // The refined step delays the full one by about a quarter of its time: only where
        // the full picture is slow enough that a sharp one earlier is worth that.
        if (slow && last_full_ms_ > kRefineAboveMs) steps.push_back({Quality::Refined, coarse});
        steps.push_back({Quality::Full, spacing_});
    }
    FrameView view{camera_.params, ps.centre, ps.radius, ps.delta0, ps.scene.render.clip_planes, cut_, spacing_};
    renderer_->start(std::move(steps), view, view_serial_);
    log_.job_started(now, view_serial_);
    scene_dirty_ = false;
}

void ViewerApp::collect_renders(double now) {
    if (pane_renderer_ && !pane_renderer_->poll(now).empty()) {
        pane_shown_ = true;
        fresh_picture_ = true;
    }
    for (const JobCancelled& c : renderer_->take_cancelled()) log_.cancelled(c);
    for (const StepDone& d : renderer_->poll(now)) {
        log_.step(d);
        fresh_picture_ = true;
        shown_serial_ = d.serial;
        stats_.render_ms = d.ms;
        stats_.render = d.info;
        stats_.spacing_drawn = d.spacing;
        stats_.quality = d.quality;
        stats_.drawn_width = d.width;
        stats_.drawn_height = d.height;
        if (d.quality == Quality::Full) last_full_ms_ = d.ms;
        if (frames_left_ > 0 && d.quality == Quality::Full) {
            frame_times_.push_back(d.ms);
            if (--frames_left_ == 0)
                report_frames();
            else
                scene_dirty_ = true;  // the next timed frame
        }
    }
    if (screenshot_ && full_shown()) redraw_ui(1);  // present until the screenshot is taken
}

void ViewerApp::present() {
    if (ui_visible_) {
        imgui_->begin_frame();
        draw_viewer_ui(*this, editor_);
        imgui_->end_frame();
    }
    const bool full = full_shown();
    FrameRecipe recipe;
    recipe.source = renderer_->display_image();
    if (const std::optional<VkRect2D> rect = pane_rect(); rect && pane_renderer_ && pane_shown_)
        recipe.inset = FrameRecipe::Inset{pane_renderer_->display_image(), rect->extent, rect->offset};
    if (ui_visible_) recipe.overlay = [&](VkCommandBuffer cb) { imgui_->draw(cb); };
    // A screenshot shows the full setting of the latest view, and the UI once it settled.
    recipe.read_back = screenshot_.has_value() && full && (!ui_visible_ || screenshot_warmup_ == 0);
    std::optional<FrameResult> result = presenter_->draw(recipe);
    if (!result) return;  // out of date: recreated on the next turn, drawn then

    const double now = glfwGetTime();
    last_progress_frame_ = now;
    stats_.frame_ms = result->frame_ms;
    if (fresh_picture_) log_.shown(now, shown_serial_);
    log_.frame({now, result->frame_ms, stats_.quality, fresh_picture_, shown_serial_});
    if (ui_visible_ && fresh_picture_) redraw_ui(1);  // the panel shows this picture's time next frame
    fresh_picture_ = false;
    if (ui_frames_ > 0) --ui_frames_;
    if (screenshot_warmup_ > 0 && full) --screenshot_warmup_;
    if (screenshot_ && result->picture) {
        const VkExtent2D e = presenter_->extent();
        write_png_rgba8(*screenshot_, *result->picture);
        std::cout << "view: screenshot " << *screenshot_ << " (" << e.width << "x" << e.height << ")" << std::endl;
        screenshot_.reset();
    }
}

void ViewerApp::update_renderer_scene() {
    // The boxes `voltex render` draws at this spacing (sized for its drafts too).
    renderer_->set_scene(draw_volumes(scene_.prepared, scene_.gpu), visible_boxes(scene_, false, spacing_));
    if (pane_renderer_) {
        pane_renderer_->set_scene(draw_volumes(scene_.prepared, scene_.gpu), visible_boxes(scene_, true));
        pane_dirty_ = true;
    }
}

void ViewerApp::report_frames() {
    const VkExtent2D e = presenter_->extent();
    char text[512];
    std::snprintf(text, sizeof text,
                  "view: %zu frames at %ux%u, %s, %s, spacing %g, %u slices: median %.2f ms, min %.2f, max %.2f "
                  "(full-quality renders, first part to last, UI %s) on %s",
                  frame_times_.size(), e.width, e.height, framebuffer_name(framebuffer_),
                  encoding_name(volume(0).textures.encoding), spacing_, stats_.render.planes, median(frame_times_),
                  *std::min_element(frame_times_.begin(), frame_times_.end()),
                  *std::max_element(frame_times_.begin(), frame_times_.end()), ui_visible_ ? "on" : "off",
                  ctx_->device_name().c_str());
    std::cout << text << std::endl;
    if (quit_after_frames_) quit();
}

}  // namespace voltex
