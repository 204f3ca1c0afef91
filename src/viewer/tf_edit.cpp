#include "viewer/tf_edit.h"

#include <algorithm>
#include <limits>

namespace voltex {
namespace {

template <std::size_t N>
std::size_t set_point(std::vector<std::array<float, N>>& rows, const std::array<float, N>& row) {
    auto it = std::lower_bound(rows.begin(), rows.end(), row[0],
                               [](const std::array<float, N>& r, float x) { return r[0] < x; });
    if (it != rows.end() && (*it)[0] == row[0]) {
        *it = row;
    } else {
        it = rows.insert(it, row);
    }
    return std::size_t(it - rows.begin());
}

template <std::size_t N>
float clamp_between_neighbours(const std::vector<std::array<float, N>>& rows, std::size_t i, float x) {
    float lo = i > 0 ? rows[i - 1][0] : -std::numeric_limits<float>::max();
    float hi = i + 1 < rows.size() ? rows[i + 1][0] : std::numeric_limits<float>::max();
    return std::clamp(x, lo, hi);
}

float clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }

}  // namespace

std::size_t set_opacity_point(TransferFunction& tf, float x, float a) {
    return set_point(tf.opacity, {x, clamp01(a)});
}

std::size_t set_color_point(TransferFunction& tf, float x, const std::array<float, 3>& rgb) {
    return set_point(tf.color, {x, clamp01(rgb[0]), clamp01(rgb[1]), clamp01(rgb[2])});
}

void move_opacity_point(TransferFunction& tf, std::size_t i, float x, float a) {
    if (i >= tf.opacity.size()) return;
    tf.opacity[i] = {clamp_between_neighbours(tf.opacity, i, x), clamp01(a)};
}

void move_color_point(TransferFunction& tf, std::size_t i, float x) {
    if (i >= tf.color.size()) return;
    tf.color[i][0] = clamp_between_neighbours(tf.color, i, x);
}

bool remove_opacity_point(TransferFunction& tf, std::size_t i) {
    if (tf.opacity.size() <= 1 || i >= tf.opacity.size()) return false;
    tf.opacity.erase(tf.opacity.begin() + std::ptrdiff_t(i));
    return true;
}

bool remove_color_point(TransferFunction& tf, std::size_t i) {
    if (tf.color.size() <= 1 || i >= tf.color.size()) return false;
    tf.color.erase(tf.color.begin() + std::ptrdiff_t(i));
    return true;
}

TfWindow tf_window(const TransferFunction& tf) {
    float lo = std::numeric_limits<float>::max(), hi = -std::numeric_limits<float>::max();
    for (const auto& p : tf.color) lo = std::min(lo, p[0]), hi = std::max(hi, p[0]);
    for (const auto& p : tf.opacity) lo = std::min(lo, p[0]), hi = std::max(hi, p[0]);
    if (lo > hi) return {};
    return {(lo + hi) / 2, hi - lo};
}

void set_tf_window(TransferFunction& tf, TfWindow wl) {
    const TfWindow old = tf_window(tf);
    const float width = std::max(wl.width, 1e-6f);
    // A single point (zero width) can only move.
    const float scale = old.width > 0 ? width / old.width : 1.0f;
    auto map = [&](float x) { return wl.level + (x - old.level) * scale; };
    for (auto& p : tf.color) p[0] = map(p[0]);
    for (auto& p : tf.opacity) p[0] = map(p[0]);
}

float TfAxis::to_data(float tf_x) const {
    if (space == TransferFunction::Space::Data) return tf_x;
    return data.min + tf_x * (data.max - data.min);
}

float TfAxis::to_tf(float data_x) const {
    if (space == TransferFunction::Space::Data) return data_x;
    const float span = data.max - data.min;
    return span > 0 ? (data_x - data.min) / span : 0.0f;
}

}  // namespace voltex
