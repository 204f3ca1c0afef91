// Line and bar charts rendered straight to PNG, for the benchmark commands
// (`bench compress --plot`, `tradeoff --plot`, `memory`), with no plotting tool needed.
//
// Fill in a plain struct and call render_*; the draw_* forms return the Canvas instead, for
// callers that show or post-process the chart. Colours come from a fixed colour-blind-safe
// palette (Okabe & Ito), and each series also gets its own marker shape, so series stay
// distinguishable in greyscale too.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "plot/canvas.h"

namespace voltex {

struct Series {
    std::string label;         // legend text; an empty label leaves the series out of the legend
    std::vector<double> x, y;  // same length; non-finite points (and non-positive ones on a
                               // log axis) are skipped and break the line
    bool lines = true;
    bool markers = true;
    std::vector<std::string> point_labels;  // optional text beside each point (may be shorter)
};

struct Chart {
    std::string title, x_label, y_label;
    bool log_x = false, log_y = false;
    std::vector<Series> series;
    // Drawn as a broad grey band beneath the series, e.g. the Pareto front of a trade-off.
    std::vector<std::pair<double, double>> highlight_polyline;
    std::string highlight_label;  // legend text for the band; empty: not in the legend
};

struct BarChart {
    std::string title, y_label;
    std::vector<std::string> groups;          // x categories, labelled under the axis
    std::vector<std::string> bar_labels;      // one per bar within a group, shown in the legend
    std::vector<std::vector<double>> values;  // values[group][bar]; missing or NaN: no bar
    std::optional<double> reference_line;     // dashed horizontal line, e.g. a memory budget
    std::string reference_label;
    bool log_y = false;        // bars then rise from the bottom of the axis
    bool value_labels = true;  // print each bar's value above it where it fits
};

// Palette colour i (wrapping after 8); series and bars are coloured in this order.
Color palette_color(std::size_t i);

// Throw voltex::Error for charts smaller than 240x180 or series whose x and y lengths differ;
// render_* also throw voltex::Error("PATH: ...") if the PNG cannot be written.
Canvas draw_line_chart(const Chart& chart, uint32_t width = 900, uint32_t height = 600);
Canvas draw_bar_chart(const BarChart& chart, uint32_t width = 900, uint32_t height = 600);
void render_line_chart(const Chart& chart, const std::string& png_path, uint32_t width = 900,
                       uint32_t height = 600);
void render_bar_chart(const BarChart& chart, const std::string& png_path, uint32_t width = 900,
                      uint32_t height = 600);

}  // namespace voltex
