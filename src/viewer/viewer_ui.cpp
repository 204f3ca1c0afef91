#include "viewer/viewer_ui.h"

#include <algorithm>

#include <imgui.h>

#include "viewer/viewer_app.h"

namespace voltex {
namespace {

constexpr float kPanelWidth = 380;

std::string mib(uint64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return text;
}

void settings_section(ViewerApp& app) {
    const ViewerStats& s = app.stats();
    VkExtent2D e = app.drawn_size();
    ImGui::Text("%s", app.device_name().c_str());
    ImGui::Text("%ux%u  %s  spacing %.4g voxel", e.width, e.height, framebuffer_name(app.framebuffer()),
                app.spacing());
    ImGui::TextDisabled("target %s", app.framebuffer_reason().c_str());
    // Which picture is on screen: a draft while the view moves, then the refinement steps.
    const ImVec4 shade = s.quality == Quality::Full ? ImVec4(0.6f, 1, 0.6f, 1) : ImVec4(1, 0.8f, 0.3f, 1);
    ImGui::TextColored(shade, "%s %ux%u, spacing %.4g%s", quality_name(s.quality), s.drawn_width, s.drawn_height,
                       s.spacing_drawn, app.full_shown() ? "" : "  (refining)");
    ImGui::Text("render %.1f ms  (%u slices, %u draws)", s.render_ms, s.render.planes, s.render.draw_calls);
    ImGui::Text("frame  %.1f ms", s.frame_ms);

    int pane = app.pane() ? *app.pane() + 1 : 0;
    const char* pane_names[] = {"off", "sagittal", "coronal", "axial"};
    if (ImGui::Combo("section pane (P)", &pane, pane_names, 4))
        app.set_pane(pane == 0 ? std::nullopt : std::optional<int>(pane - 1));
    if (!app.pane_note().empty()) ImGui::TextWrapped("%s", app.pane_note().c_str());

    int fb = int(app.framebuffer());
    const char* fb_names[] = {"rgba8", "rgba16f", "rgba32f"};
    if (ImGui::Combo("framebuffer", &fb, fb_names, 3)) app.set_framebuffer(FramebufferFormat(fb));
    float spacing = float(app.spacing());
    if (ImGui::SliderFloat("spacing", &spacing, 0.0625f, 8.0f, "%.4g voxel", ImGuiSliderFlags_Logarithmic))
        app.set_spacing(double(spacing));
    // Every encoding, for the selected volume; E cycles all volumes through them.
    int enc = int(app.encoding());
    const char* names[kAllEncodings.size()];
    for (std::size_t i = 0; i < kAllEncodings.size(); ++i) names[i] = encoding_name(kAllEncodings[i]);
    if (ImGui::Combo("encoding (E)", &enc, names, int(kAllEncodings.size())))
        app.set_encoding(app.selected_volume(), Encoding(enc));
    if (!app.status_note().empty()) ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "%s", app.status_note().c_str());
}

void memory_section(ViewerApp& app) {
    auto bytes = app.texture_bytes();
    for (Encoding e : kAllEncodings) {
        uint64_t would = 0;
        for (std::size_t i = 0; i < app.volume_count(); ++i) would += app.texture_bytes_if(i, e);
        auto it = bytes.find(e);
        if (it != bytes.end())
            ImGui::Text("%-12s textures: %s on the device", encoding_name(e), mib(it->second).c_str());
        else
            ImGui::TextDisabled("%-12s textures: would take %s", encoding_name(e), mib(would).c_str());
    }
}

void encode_section(ViewerApp& app) {
    EncodeStatus st = app.encode_status();
    if (!st.stage.empty()) {
        char label[96];
        std::snprintf(label, sizeof label, "volume %zu: %s %.0f%%", st.volume, st.stage.c_str(), st.fraction * 100);
        ImGui::ProgressBar(float(st.fraction), ImVec2(-1, 0), label);
        if (st.queued) ImGui::Text("%zu more queued", st.queued);
    } else if (st.busy) {
        ImGui::ProgressBar(1.0f, ImVec2(-1, 0), "uploading");
    } else {
        ImGui::TextDisabled("textures up to date (%zu encodes superseded)", st.cancelled);
    }
}

void volumes_section(ViewerApp& app) {
    for (std::size_t i = 0; i < app.volume_count(); ++i) {
        const PreparedVolume& v = app.volume(i);
        ImGui::PushID(int(i));
        bool visible = app.volume_state(i).visible;
        if (ImGui::Checkbox("##visible", &visible)) app.set_visible(i, visible);
        ImGui::SameLine();
        std::string name = v.spec.path.substr(v.spec.path.find_last_of('/') + 1);
        char label[256];
        std::snprintf(label, sizeof label, "%s  (%s)", name.c_str(), encoding_name(v.textures.encoding));
        if (ImGui::Selectable(label, app.selected_volume() == i)) app.select_volume(i);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("%s\n%ux%ux%u %s, %zu of %zu bricks uploaded (the others are empty)%s%s",
                              v.spec.path.c_str(), v.dims[0], v.dims[1], v.dims[2], voxel_type_name(v.type),
                              v.textures.bricks.size(), v.textures.plan.size(), is_scalar(v.textures.encoding) ? "\n" : "",
                              is_scalar(v.textures.encoding) ? window_text(v.textures.window, v.range).c_str() : "");
        ImGui::PopID();
    }
}

// The selected volume's crop box: one range slider per axis; dragging a handle moves that
// face at once (only the draw boxes change).
void crop_section(ViewerApp& app) {
    const std::size_t i = app.selected_volume();
    const PreparedVolume& v = app.volume(i);
    const std::optional<VoxelBox>& crop = app.volume_state(i).crop;
    bool on = crop.has_value();
    if (ImGui::Checkbox("crop box", &on)) {
        VoxelBox whole{{0, 0, 0}, v.dims};
        app.set_crop(i, on ? std::optional<VoxelBox>(whole) : std::nullopt);
    }
    if (!crop) return;
    VoxelBox box = *crop;
    bool changed = false;
    for (int a = 0; a < 3; ++a) {
        int lo = int(box.lo[a]), hi = int(box.hi[a]);
        const char* label[] = {"x voxels", "y voxels", "z voxels"};
        if (ImGui::DragIntRange2(label[a], &lo, &hi, 1.0f, 0, int(v.dims[a]), "%d", "%d", ImGuiSliderFlags_AlwaysClamp)) {
            lo = std::clamp(lo, 0, int(v.dims[a]) - 1);
            hi = std::clamp(hi, lo + 1, int(v.dims[a]));
            box.lo[a] = uint32_t(lo);
            box.hi[a] = uint32_t(hi);
            changed = true;
        }
    }
    if (changed) app.set_crop(i, box);
}

void tf_section(ViewerApp& app, TfEditorState& editor) {
    const std::size_t i = app.selected_volume();
    const PreparedVolume& v = app.volume(i);
    TransferFunction tf = app.volume_state(i).tf;
    std::string name = tf.name.substr(tf.name.find_last_of('/') + 1);
    ImGui::Text("transfer function: %s", name.c_str());
    if (!v.editable()) {
        ImGui::TextWrapped("Fixed: a pre-classified KTX2 texture: its TF and encoding are baked in");
        return;
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("next preset (T)")) app.next_preset(i);
    TfAxis axis{v.range, tf.space};
    if (tf_editor(editor, tf, app.volume_state(i).histogram, axis)) app.set_tf(i, tf);
    if (is_scalar(v.textures.encoding))
        ImGui::TextDisabled("%s: TF edits rewrite the TF tables only", encoding_name(v.textures.encoding));
    ImGui::TextDisabled("opacity on a square-root scale, histogram log-scaled");
}

void help_window(ViewerApp& app) {
    ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, io.DisplaySize.y * 0.5f), ImGuiCond_Always,
                            ImVec2(0.5f, 0.5f));
    bool open = true;
    if (ImGui::Begin("keys and mouse", &open, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse))
        ImGui::TextUnformatted(viewer_bindings_text());
    ImGui::End();
    if (!open) app.set_help_visible(false);
}

}  // namespace

const char* viewer_bindings_text() {
    return "left drag          orbit (arcball)\n"
           "right drag, wheel  zoom\n"
           "middle drag,\n"
           "shift+left drag    pan\n"
           "R                  reset the camera\n"
           "C                  cut: a plane through the centre facing you, near half away\n"
           "E                  next texture encoding (every volume)\n"
           "+ / -              slice spacing x2 / /2\n"
           "F                  next framebuffer precision\n"
           "T                  next TF preset (selected volume)\n"
           "P                  section pane: sagittal, coronal, axial, off\n"
           "K                  caps: clip planes show the section where they cut\n"
           "G                  pane and caps in a grayscale window instead of the TF\n"
           "S                  screenshot to voltex-view-N.png\n"
           "H, F1              this help\n"
           "U                  hide / show the UI\n"
           "Esc, Q             quit\n"
           "TF curve: drag a point, double-click adds, right-click removes,\n"
           "          middle or ctrl+left drag: window/level\n"
           "colour strip: click picks a colour, drag moves, double-click adds\n";
}

void draw_viewer_ui(ViewerApp& app, TfEditorState& editor) {
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(kPanelWidth, 0), ImGuiCond_FirstUseEver);
    if (ImGui::Begin("voltex")) {
        settings_section(app);
        if (ImGui::CollapsingHeader("volumes", ImGuiTreeNodeFlags_DefaultOpen)) {
            volumes_section(app);
            crop_section(app);
        }
        if (ImGui::CollapsingHeader("transfer function", ImGuiTreeNodeFlags_DefaultOpen)) tf_section(app, editor);
        if (ImGui::CollapsingHeader("memory and encoding", ImGuiTreeNodeFlags_DefaultOpen)) {
            memory_section(app);
            encode_section(app);
        }
        ImGui::TextDisabled("H: keys and mouse");
    }
    ImGui::End();
    if (app.help_visible()) help_window(app);
    if (!app.full_shown()) {
        // Also on the picture itself, where the eye is while dragging: which quality it is.
        const ViewerStats& s = app.stats();
        ImGuiIO& io = ImGui::GetIO();
        char text[96];
        std::snprintf(text, sizeof text, "%s %ux%u, spacing %.3g", quality_name(s.quality), s.drawn_width,
                      s.drawn_height, s.spacing_drawn);
        ImVec2 size = ImGui::CalcTextSize(text);
        ImGui::GetForegroundDrawList()->AddText(ImVec2(io.DisplaySize.x - size.x - 12, 10),
                                                IM_COL32(255, 205, 80, 255), text);
    }
}

}  // namespace voltex
