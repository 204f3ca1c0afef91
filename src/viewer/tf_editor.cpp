#include "viewer/tf_editor.h"

#include <algorithm>
#include <cmath>

#include <imgui.h>

namespace voltex {
namespace {

constexpr float kCurveHeight = 150, kStripHeight = 18, kPickRadius = 6;

// Screen placement of the editor: data value <-> x pixel, opacity <-> y pixel. Opacity is
// shown on a square-root scale: preset opacities per voxel are small (0.01 - 0.1) and would
// otherwise hug the bottom.
struct Frame {
    ImVec2 origin, size;
    float lo, hi;  // data values at the left and right edges
    float x_of(float data) const { return origin.x + (data - lo) / (hi - lo) * size.x; }
    float data_of(float x) const { return lo + (x - origin.x) / size.x * (hi - lo); }
    float y_of(float a) const { return origin.y + size.y * (1 - std::sqrt(std::clamp(a, 0.0f, 1.0f))); }
    float a_of(float y) const {
        float s = std::clamp(1 - (y - origin.y) / size.y, 0.0f, 1.0f);
        return s * s;
    }
};

ImU32 rgb_u32(const Rgba& c, float alpha) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, alpha)); }

float distance(ImVec2 a, ImVec2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

int nearest_opacity_point(const TransferFunction& tf, const TfAxis& axis, const Frame& f, ImVec2 mouse) {
    int best = -1;
    float best_d = kPickRadius;
    for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
        float x = std::clamp(axis.to_data(tf.opacity[i][0]), f.lo, f.hi);
        float d = distance(ImVec2(f.x_of(x), f.y_of(tf.opacity[i][1])), mouse);
        if (d <= best_d) best = int(i), best_d = d;
    }
    return best;
}

int nearest_color_point(const TransferFunction& tf, const TfAxis& axis, const Frame& f, float mouse_x) {
    int best = -1;
    float best_d = kPickRadius;
    for (std::size_t i = 0; i < tf.color.size(); ++i) {
        float d = std::abs(f.x_of(std::clamp(axis.to_data(tf.color[i][0]), f.lo, f.hi)) - mouse_x);
        if (d <= best_d) best = int(i), best_d = d;
    }
    return best;
}

void draw_histogram(ImDrawList* dl, const Frame& f, const std::vector<uint64_t>& histogram) {
    uint64_t top = 0;
    for (uint64_t c : histogram) top = std::max(top, c);
    if (top == 0) return;
    const float log_top = std::log1p(float(top));
    const float bin_w = f.size.x / float(histogram.size());
    for (std::size_t i = 0; i < histogram.size(); ++i) {
        if (histogram[i] == 0) continue;
        float h = std::log1p(float(histogram[i])) / log_top * f.size.y;
        float x0 = f.origin.x + float(i) * bin_w;
        dl->AddRectFilled(ImVec2(x0, f.origin.y + f.size.y - h), ImVec2(x0 + bin_w, f.origin.y + f.size.y),
                          IM_COL32(110, 110, 120, 140));
    }
}

// The curve as classification sees it: sampled from evaluate(), so steps and the clamping
// beyond the end points show as they are, tinted by the TF's colour.
void draw_curve(ImDrawList* dl, const Frame& f, const TransferFunction& tf, const TfAxis& axis) {
    const int columns = std::max(2, int(f.size.x));
    std::vector<ImVec2> line;
    for (int i = 0; i < columns; ++i) {
        float x = f.origin.x + f.size.x * float(i) / float(columns - 1);
        Rgba c = evaluate(tf, axis.to_tf(f.data_of(x)));
        float y = f.y_of(c.a);
        dl->AddLine(ImVec2(x, y), ImVec2(x, f.origin.y + f.size.y), rgb_u32(c, 0.45f));
        line.push_back(ImVec2(x, y));
    }
    dl->AddPolyline(line.data(), int(line.size()), IM_COL32(255, 255, 255, 230), 0, 1.5f);
}

bool curve_area(TfEditorState& st, TransferFunction& tf, const TfAxis& axis, const Frame& f) {
    ImGui::InvisibleButton("curve", f.size,
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                               ImGuiButtonFlags_MouseButtonMiddle);
    const ImGuiIO& io = ImGui::GetIO();
    const ImVec2 m = io.MousePos;
    const bool hovered = ImGui::IsItemHovered();
    bool changed = false;
    const int under = hovered ? nearest_opacity_point(tf, axis, f, m) : -1;
    const bool window_drag_start = hovered && (ImGui::IsMouseClicked(ImGuiMouseButton_Middle) ||
                                               (io.KeyCtrl && ImGui::IsMouseClicked(ImGuiMouseButton_Left)));
    if (window_drag_start) {
        st.dragging_window = true;
        st.window_start = tf_window(tf);
    } else if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && under < 0) {
        st.drag_opacity = int(set_opacity_point(tf, axis.to_tf(f.data_of(m.x)), f.a_of(m.y)));
        changed = true;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) {
        st.drag_opacity = under;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under >= 0) {
        changed = remove_opacity_point(tf, std::size_t(under));
    }

    if (st.drag_opacity >= 0 && ImGui::IsMouseDown(ImGuiMouseButton_Left) && !st.dragging_window) {
        float x = axis.to_tf(std::clamp(f.data_of(m.x), f.lo, f.hi));
        auto before = tf.opacity[std::size_t(st.drag_opacity)];
        move_opacity_point(tf, std::size_t(st.drag_opacity), x, f.a_of(m.y));
        changed = changed || before != tf.opacity[std::size_t(st.drag_opacity)];
    } else {
        st.drag_opacity = -1;
    }

    if (st.dragging_window) {
        if (ImGui::IsMouseDown(ImGuiMouseButton_Middle) || ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            // Drag delta since the press: sideways moves the level, up widens the window.
            ImVec2 d(m.x - io.MouseClickedPos[ImGui::IsMouseDown(ImGuiMouseButton_Middle) ? 2 : 0].x,
                     m.y - io.MouseClickedPos[ImGui::IsMouseDown(ImGuiMouseButton_Middle) ? 2 : 0].y);
            TfWindow wl = st.window_start;
            float level_data = axis.to_data(wl.level) + d.x / f.size.x * (f.hi - f.lo);
            wl.level = axis.to_tf(level_data);
            wl.width = st.window_start.width * std::exp(-d.y / 150.0f);
            set_tf_window(tf, wl);
            changed = true;
        } else {
            st.dragging_window = false;
        }
    }

    ImDrawList* dl = ImGui::GetWindowDrawList();
    for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
        float x = std::clamp(axis.to_data(tf.opacity[i][0]), f.lo, f.hi);
        bool hot = int(i) == under || int(i) == st.drag_opacity;
        dl->AddCircleFilled(ImVec2(f.x_of(x), f.y_of(tf.opacity[i][1])), hot ? 5.0f : 3.5f,
                            hot ? IM_COL32(255, 220, 80, 255) : IM_COL32(240, 240, 240, 255));
    }
    if (hovered && under >= 0) {
        const auto& p = tf.opacity[std::size_t(under)];
        ImGui::SetTooltip("x %.4g  opacity %.4f", double(axis.to_data(p[0])), double(p[1]));
    }
    return changed;
}

bool color_strip(TfEditorState& st, TransferFunction& tf, const TfAxis& axis, const Frame& curve) {
    Frame f = curve;
    f.origin = ImGui::GetCursorScreenPos();
    f.size = ImVec2(curve.size.x, kStripHeight);
    ImGui::InvisibleButton("colors", f.size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    const ImVec2 m = ImGui::GetIO().MousePos;
    const bool hovered = ImGui::IsItemHovered();
    const int under = hovered ? nearest_color_point(tf, axis, f, m.x) : -1;
    bool changed = false;
    if (hovered && ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left) && under < 0) {
        float x = axis.to_tf(f.data_of(m.x));
        Rgba c = evaluate(tf, x);
        st.picked_color = int(set_color_point(tf, x, {c.r, c.g, c.b}));
        ImGui::OpenPopup("tf-color");
        changed = true;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left) && under >= 0) {
        st.drag_color = under;
    } else if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Right) && under >= 0) {
        changed = remove_color_point(tf, std::size_t(under));
    }
    if (st.drag_color >= 0) {
        if (ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
            if (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2.0f)) {
                float before = tf.color[std::size_t(st.drag_color)][0];
                move_color_point(tf, std::size_t(st.drag_color), axis.to_tf(std::clamp(f.data_of(m.x), f.lo, f.hi)));
                changed = changed || before != tf.color[std::size_t(st.drag_color)][0];
            }
        } else {
            // A click without a drag picks the colour.
            if (ImGui::GetMouseDragDelta(ImGuiMouseButton_Left, 2.0f).x == 0 &&
                ImGui::GetMouseDragDelta(ImGuiMouseButton_Left, 2.0f).y == 0) {
                st.picked_color = st.drag_color;
                ImGui::OpenPopup("tf-color");
            }
            st.drag_color = -1;
        }
    }

    ImDrawList* dl = ImGui::GetWindowDrawList();
    const int columns = std::max(1, int(f.size.x));
    for (int i = 0; i < columns; ++i) {
        float x = f.origin.x + float(i);
        Rgba c = evaluate(tf, axis.to_tf(f.data_of(x + 0.5f)));
        dl->AddRectFilled(ImVec2(x, f.origin.y), ImVec2(x + 1, f.origin.y + f.size.y), rgb_u32(c, 1.0f));
    }
    for (std::size_t i = 0; i < tf.color.size(); ++i) {
        float x = f.x_of(std::clamp(axis.to_data(tf.color[i][0]), f.lo, f.hi));
        bool hot = int(i) == under || int(i) == st.drag_color || int(i) == st.picked_color;
        ImU32 edge = hot ? IM_COL32(255, 220, 80, 255) : IM_COL32(20, 20, 20, 255);
        dl->AddTriangleFilled(ImVec2(x, f.origin.y + f.size.y - 7), ImVec2(x - 5, f.origin.y + f.size.y + 2),
                              ImVec2(x + 5, f.origin.y + f.size.y + 2), edge);
        dl->AddLine(ImVec2(x, f.origin.y), ImVec2(x, f.origin.y + f.size.y), edge, 1.0f);
    }

    if (ImGui::BeginPopup("tf-color")) {
        if (st.picked_color >= 0 && std::size_t(st.picked_color) < tf.color.size()) {
            auto& p = tf.color[std::size_t(st.picked_color)];
            float rgb[3] = {p[1], p[2], p[3]};
            ImGui::Text("colour at x = %.4g", double(axis.to_data(p[0])));
            if (ImGui::ColorPicker3("##pick", rgb, ImGuiColorEditFlags_NoSidePreview)) {
                set_color_point(tf, p[0], {rgb[0], rgb[1], rgb[2]});
                changed = true;
            }
        }
        ImGui::EndPopup();
    } else {
        st.picked_color = -1;
    }
    return changed;
}

}  // namespace

bool tf_editor(TfEditorState& st, TransferFunction& tf, const std::vector<uint64_t>& histogram,
               const TfAxis& axis) {
    Frame f;
    f.origin = ImGui::GetCursorScreenPos();
    f.size = ImVec2(std::max(100.0f, ImGui::GetContentRegionAvail().x), kCurveHeight);
    f.lo = axis.data.min;
    f.hi = axis.data.max > axis.data.min ? axis.data.max : axis.data.min + 1;

    ImDrawList* dl = ImGui::GetWindowDrawList();
    dl->AddRectFilled(f.origin, ImVec2(f.origin.x + f.size.x, f.origin.y + f.size.y), IM_COL32(25, 25, 30, 255));
    draw_histogram(dl, f, histogram);
    draw_curve(dl, f, tf, axis);
    ImGui::PushID("tf");
    bool changed = curve_area(st, tf, axis, f);
    changed = color_strip(st, tf, axis, f) || changed;
    ImGui::PopID();
    ImGui::TextDisabled("%.5g", double(f.lo));
    ImGui::SameLine(std::max(0.0f, f.size.x - 40));
    ImGui::TextDisabled("%.5g", double(f.hi));

    // Window/level as numbers, in data units.
    TfWindow wl = tf_window(tf);
    const float unit = axis.to_data(1) - axis.to_data(0);  // data units per TF unit
    float values[2] = {axis.to_data(wl.level), wl.width * unit};
    if (ImGui::DragFloat2("level / window", values, std::max(1e-3f, (f.hi - f.lo) / 500), 0, 0, "%.4g")) {
        set_tf_window(tf, {axis.to_tf(values[0]), std::max(values[1], 1e-6f) / unit});
        changed = true;
    }
    return changed;
}

}  // namespace voltex
