#include "classify/transfer_function.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/assets.h"
#include "util/error.h"

namespace voltex {
namespace {

using json = nlohmann::json;

// Linear interpolation in a table of {x, v...} rows sorted by x. Equal x in two rows is a
// step: left of it the first row's value, right of it the second's.
template <std::size_t N>
std::array<float, N - 1> lookup(const std::vector<std::array<float, N>>& rows, float x) {
    std::array<float, N - 1> out{};
    if (x <= rows.front()[0]) {
        std::copy(rows.front().begin() + 1, rows.front().end(), out.begin());
        return out;
    }
    if (x >= rows.back()[0]) {
        std::copy(rows.back().begin() + 1, rows.back().end(), out.begin());
        return out;
    }
    auto hi = std::upper_bound(rows.begin(), rows.end(), x,
                               [](float v, const std::array<float, N>& r) { return v < r[0]; });
    auto lo = hi - 1;
    float span = (*hi)[0] - (*lo)[0];
    float t = span > 0 ? (x - (*lo)[0]) / span : 1.0f;
    for (std::size_t i = 1; i < N; ++i) out[i - 1] = (*lo)[i] + t * ((*hi)[i] - (*lo)[i]);
    return out;
}

template <std::size_t N>
std::vector<std::array<float, N>> parse_rows(const json& j, const char* key,
                                             const std::string& source) {
    auto fail = [&](const std::string& what) {
        return file_error(source, std::string("transfer function '") + key + "': " + what);
    };
    if (!j.contains(key)) throw fail("missing");
    const json& arr = j.at(key);
    if (!arr.is_array() || arr.empty()) throw fail("must be a non-empty array");
    std::vector<std::array<float, N>> rows;
    for (const json& row : arr) {
        if (!row.is_array() || row.size() != N)
            throw fail("each point must be an array of " + std::to_string(N) + " numbers");
        std::array<float, N> r{};
        for (std::size_t i = 0; i < N; ++i) {
            if (!row[i].is_number()) throw fail("each point must hold numbers only");
            double v = row[i].get<double>();
            // Finite as a float too: x = 1e300 would become inf, and inf - inf in lookup() NaN.
            if (!std::isfinite(v) || std::abs(v) > std::numeric_limits<float>::max())
                throw fail("values must be finite (and within the float range)");
            if (i > 0 && (v < 0.0 || v > 1.0))
                throw fail("colour and opacity values must lie in [0, 1], got " +
                           std::to_string(v));
            r[i] = static_cast<float>(v);
        }
        if (!rows.empty() && r[0] < rows.back()[0])
            throw fail("points must be sorted by x (" + std::to_string(r[0]) + " after " +
                       std::to_string(rows.back()[0]) + ")");
        rows.push_back(r);
    }
    return rows;
}

}  // namespace

Rgba evaluate(const TransferFunction& tf, float x) {
    auto c = lookup(tf.color, x);
    auto a = lookup(tf.opacity, x);
    return {c[0], c[1], c[2], a[0]};
}

TransferFunction parse_transfer_function(const std::string& json_text,
                                         const std::string& source) {
    json j;
    try {
        j = json::parse(json_text);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers too large for a double
        throw file_error(source, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw file_error(source, "a transfer function must be a JSON object");
    TransferFunction tf;
    tf.name = source;
    if (j.contains("space") && !j["space"].is_string())
        throw file_error(source, "transfer function 'space' must be \"data\" or \"normalized\"");
    std::string space = j.value("space", std::string("normalized"));
    if (space == "data") {
        tf.space = TransferFunction::Space::Data;
    } else if (space == "normalized") {
        tf.space = TransferFunction::Space::Normalized;
    } else {
        throw file_error(source, "transfer function 'space' must be \"data\" or \"normalized\", got \"" +
                                     space + "\"");
    }
    tf.color = parse_rows<4>(j, "color", source);
    tf.opacity = parse_rows<2>(j, "opacity", source);
    return tf;
}

std::vector<std::string> preset_names() {
    // assets/tf/README.md says where each one's control points come from.
    return {"ct-bone", "ct-soft-tissue", "ct-lung", "ct-angio", "mr-default", "mr-angio", "mri-brain", "grayscale"};
}

TransferFunction load_transfer_function(const std::string& name_or_path) {
    std::string path = name_or_path;
    auto presets = preset_names();
    bool is_preset = std::find(presets.begin(), presets.end(), name_or_path) != presets.end();
    if (is_preset) path = asset_path("tf/" + name_or_path + ".json");
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::string known;
        for (auto& p : presets) known += (known.empty() ? "" : ", ") + p;
        throw file_error(name_or_path, "no such transfer-function file or preset (presets: " +
                                           known + ")");
    }
    std::stringstream ss;
    ss << in.rdbuf();
    TransferFunction tf = parse_transfer_function(ss.str(), path);
    tf.name = name_or_path;
    return tf;
}

std::string transfer_function_to_json(const TransferFunction& tf) {
    json j;
    j["space"] = tf.space == TransferFunction::Space::Data ? "data" : "normalized";
    j["color"] = tf.color;
    j["opacity"] = tf.opacity;
    return j.dump(2);
}

}  // namespace voltex
