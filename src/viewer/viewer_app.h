// ViewerApp: the `voltex view` window. It owns the Vulkan context, the scene, the renderer,
// the swapchain, the UI and the background encoder, and runs the main loop.
//
// The loop never waits for a volume render: the ProgressiveRenderer renders in parts on the
// GPU while the loop handles input, runs the script and presents the UI over the last
// picture that finished. While the camera moves (or a TF is edited) it renders drafts;
// when input stops for kMotionSettleSeconds it refines to the full setting, each step shown
// as it completes, and new input takes over between parts. Without changes it sleeps in
// glfwWaitEvents.
//
// Its public methods are the viewer's actions: the GLFW callbacks, the ImGui panels and the
// --script runner all call these, so scripted tests exercise the same paths as the mouse.
#pragma once
#include <algorithm>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "scene/scene.h"
#include "viewer/background_encoder.h"
#include "viewer/camera_controller.h"
#include "viewer/frame_log.h"
#include "viewer/progressive_renderer.h"
#include "viewer/tf_editor.h"
#include "viewer/viewer_scene.h"
#include "viewer/window.h"

namespace voltex {

class Presenter;
class ImGuiLayer;
class ScriptRunner;

struct ViewerOptions {
    Scene scene;              // render.width/height: the window's initial size
    std::string script_path;  // --script FILE (viewer_script.h)
    std::string stats_path;   // --stats FILE: every render, frame and input (frame_log.h), at exit
    uint32_t frames = 0;      // --frames N: render N frames, print the median time, quit
    bool validation = false;  // also on with VOLTEX_VALIDATION=1
    bool show_ui = true;      // --no-ui starts with the overlay hidden
};

// Shown in the UI; the frame times also go to stdout for --frames.
struct ViewerStats {
    double render_ms = 0;    // the picture on screen: its render, first part to last
    double frame_ms = 0;     // last present's CPU time
    FrameInfo render;        // slices etc. of that render
    double spacing_drawn = 0;  // voxels, after the interactive factor
    Quality quality = Quality::Full;  // of the picture on screen
    uint32_t drawn_width = 0, drawn_height = 0;  // its resolution
};

// Drafts and refined pictures use draft_spacing() of the slice spacing (scene/gpu_scene.h);
// when the motion stops for kMotionSettleSeconds the chosen spacing is drawn again.
constexpr double kMotionSettleSeconds = 0.15;

class ViewerApp {
public:
    explicit ViewerApp(const ViewerOptions& options);
    ~ViewerApp();
    ViewerApp(const ViewerApp&) = delete;
    ViewerApp& operator=(const ViewerApp&) = delete;

    // Runs until quit or the window closes. Returns the exit status: 0, or 3 if the
    // validation layer reported anything (as `voltex render` does).
    int run();

    // --- input, as GLFW reports it (framebuffer pixels, GLFW key and button codes).
    // Letters and +/- arrive as typed characters, so they follow the keyboard layout.
    void typed(unsigned codepoint);
    void key(int glfw_key);  // keys that type nothing: Esc, F1
    void mouse_button(int glfw_button, bool pressed, int mods, double x, double y);
    void mouse_move(double x, double y);
    void scroll(double clicks);

    // --- camera
    const CameraParams& camera() const { return camera_.params; }
    void set_camera(const CameraParams& p);
    void reset_camera();
    bool interactive() const { return interactive_; }
    // The picture on screen shows the latest view (every input so far), at any quality.
    bool view_shown() const { return shown_serial_ == view_serial_ && !scene_dirty_; }
    // ... at full quality, with nothing more to render.
    bool full_shown() const;
    std::optional<Quality> rendering() const { return renderer_ ? renderer_->running() : std::nullopt; }

    // --- volumes and transfer functions
    std::size_t volume_count() const { return scene_.prepared.volumes.size(); }
    const PreparedVolume& volume(std::size_t i) const { return scene_.prepared.volumes.at(i); }
    const ViewerVolumeState& volume_state(std::size_t i) const { return scene_.state.at(i); }
    std::size_t selected_volume() const { return selected_; }
    void select_volume(std::size_t i);
    // Scalar encodings: shown at the next frame, only the TF tables rewritten, unless the TF
    // leaves the scalar window; then, and for pre-classified ones, re-encodes in the background.
    void set_tf(std::size_t i, const TransferFunction& tf);
    void next_preset(std::size_t i);
    void set_visible(std::size_t i, bool visible);
    // Crops volume i to a box of its voxels (std::nullopt: the whole volume), at once: the
    // draw boxes change, not the textures. Throws voltex::Error for a box outside the volume.
    void set_crop(std::size_t i, std::optional<VoxelBox> box);

    // --- settings
    double spacing() const { return spacing_; }
    void set_spacing(double voxels);
    FramebufferFormat framebuffer() const { return framebuffer_; }
    const std::string& framebuffer_reason() const { return framebuffer_reason_; }  // why this one
    void set_framebuffer(FramebufferFormat f);
    Encoding encoding() const;      // what the next encode of the selected volume produces
    void set_encoding(Encoding e);  // re-encodes every editable volume in the background
    void set_encoding(std::size_t i, Encoding e);  // one volume
    void next_encoding();           // every editable volume to the encoding after the selected one's
    const std::string& status_note() const { return note_; }  // e.g. why an edit re-encodes
    bool ui_visible() const { return ui_visible_; }
    void set_ui_visible(bool v);
    bool help_visible() const { return help_visible_; }
    void set_help_visible(bool v);
    // A cut: a plane through the scene's centre facing the camera, the near half cut away (C).
    bool cut() const { return cut_; }
    void set_cut(bool on);
    // Caps (K): every clip plane, the cut's too, shows the section where it cuts a scalar
    // volume, opaque (`voltex render --caps on`).
    bool caps() const { return caps_; }
    void set_caps(bool on);
    // G: the section pane and the caps in a grayscale window (the scene's --window, else the
    // span of the selected volume's TF points) instead of the TF's colour.
    bool grayscale() const { return grayscale_; }
    void set_grayscale(bool on);

    // --- the section pane: a section through the scene's centre normal to axis 0, 1 or 2
    // (sagittal, coronal, axial), drawn from the same textures as the 3D view (scalar
    // encodings only) through the TF, or the scene's window, in a square at the bottom right.
    std::optional<int> pane() const { return pane_axis_; }
    void set_pane(std::optional<int> axis);
    void next_pane();                                  // P: off, sagittal, coronal, axial, off
    std::optional<VkRect2D> pane_rect() const;         // where it is drawn, if it fits
    const std::string& pane_note() const { return pane_note_; }  // why there is none

    // --- window
    void resize_window(uint32_t width, uint32_t height);
    void minimise();
    void restore();
    // No window manager (plain Xvfb) ignores iconify requests; the script then asks the
    // viewer to behave as if minimised, which exercises the same waiting path.
    void pretend_minimised(bool on);
    bool minimised() const;
    VkExtent2D window_size() const;  // framebuffer pixels
    VkExtent2D drawn_size() const;   // swapchain extent

    // --- frames, screenshots, encodes
    void request_screenshot(const std::string& path);  // atomic PNG of the next frame
    bool screenshot_pending() const { return screenshot_.has_value(); }
    void request_frames(uint32_t n);  // N full renders; prints their median time
    bool frames_pending() const { return frames_left_ > 0; }
    bool encodes_idle() const;
    EncodeStatus encode_status() const;
    const ViewerStats& stats() const { return stats_; }
    std::map<Encoding, uint64_t> texture_bytes() const;
    // Device bytes the volume's textures would take in encoding `e` (image requirements).
    uint64_t texture_bytes_if(std::size_t volume, Encoding e) const;
    std::string device_name() const;
    void quit() { quit_ = true; }

private:
    void install_callbacks();
    void wait_for_events();
    void collect_encodes();
    void update_motion();
    bool ensure_swapchain();  // false while there is nothing to draw on (minimised)
    void ensure_renderer();
    void report_frames();
    void moved(const char* cause);  // the view moves: drafts until it settles
    void invalidate(const char* cause);  // the picture must be rendered again
    void schedule(double now);           // starts the render the view needs, if any
    void collect_renders(double now);
    void present();
    void write_tables(double step);      // pre-integration tables for a slice step
    void ensure_pane();
    SectionSpec pane_section() const;  // the named plane the pane shows (pane_axis_ set)
    void wait_for_renders();           // both renderers' parts in flight done
    void redraw_ui(int frames = 3) { ui_frames_ = std::max(ui_frames_, frames); }
    // ImGui needs a few frames after each input event (hover, clicks); without the UI, input
    // redraws only through what it changes.
    void input_seen() {
        if (ui_visible_) redraw_ui();
    }
    void shutdown_gpu();
    void update_renderer_scene();
    void submit_encode(std::size_t i, const TransferFunction& tf, Encoding e);

    ViewerOptions options_;
    GlfwLibrary glfw_;
    std::unique_ptr<VulkanContext> ctx_;
    std::unique_ptr<WorkerPool> pool_;     // the first prepare's, then the background encoder's (lower priority)
    std::unique_ptr<WorkerPool> ui_pool_;  // the UI thread's (pre-integration tables)
    ViewerScene scene_;
    std::unique_ptr<Window> window_;
    std::unique_ptr<Surface> surface_;
    std::unique_ptr<Presenter> presenter_;
    std::unique_ptr<ProgressiveRenderer> renderer_;
    std::unique_ptr<ProgressiveRenderer> pane_renderer_;  // while the pane is on
    std::optional<int> pane_axis_;
    bool pane_dirty_ = false, pane_shown_ = false;
    uint64_t pane_serial_ = 0;
    std::string pane_note_;
    std::unique_ptr<ImGuiLayer> imgui_;
    std::unique_ptr<BackgroundEncoder> encoder_;
    std::vector<PendingVolumeUpload> uploads_;  // encoded textures on their way to the device
    std::unique_ptr<ScriptRunner> script_;

    CameraController camera_;
    TfEditorState editor_;
    std::size_t selected_ = 0;
    double spacing_ = 0.5;
    FramebufferFormat framebuffer_ = FramebufferFormat::Rgba16f;
    bool ui_visible_ = true, help_visible_ = false, cut_ = false, caps_ = false, grayscale_ = false;
    RenderModes view_modes() const;  // the 3D view's: the scene's, the caps and the grayscale
    bool quit_ = false, pretend_minimised_ = false;
    bool scene_dirty_ = true;  // the volume picture must be rendered again
    bool interactive_ = false;
    double last_motion_ = 0;
    int ui_frames_ = 3;
    double last_progress_frame_ = 0;
    uint32_t frames_left_ = 0;
    bool quit_after_frames_ = false;
    std::vector<double> frame_times_;
    std::optional<std::string> screenshot_;
    int screenshot_warmup_ = 0;  // UI frames still to draw before the screenshot
    int screenshot_count_ = 0;
    ViewerStats stats_;
    FrameLog log_;
    uint64_t view_serial_ = 1, shown_serial_ = 0;
    bool fresh_picture_ = false;  // a render finished since the last present
    double last_full_ms_ = -1;    // the last full-quality render's time; -1 before the first
    std::string note_;
    std::string framebuffer_reason_;
};

}  // namespace voltex
