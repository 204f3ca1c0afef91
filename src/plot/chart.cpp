#include "plot/chart.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>

#include "plot/axis_ticks.h"
#include "plot/bitmap_font.h"
#include "util/error.h"
#include "util/png_io.h"

namespace voltex {
namespace {

constexpr Color kWhite{255, 255, 255, 255};
constexpr Color kInk{33, 33, 33, 255};      // title and axis labels
constexpr Color kSoftInk{80, 80, 80, 255};  // tick, point and value labels
constexpr Color kAxisColor{110, 110, 110, 255};
constexpr Color kGrid{226, 226, 226, 255};
constexpr Color kMinorGrid{242, 242, 242, 255};
constexpr Color kHighlight{200, 200, 200, 255};
constexpr Color kLegendBorder{185, 185, 185, 255};

constexpr int kMargin = 14;  // blank border around everything
constexpr int kGap = 8;      // between a label and what it labels
constexpr int kTickLength = 5, kMinorTickLength = 3;
constexpr int kGroupLabelGap = 6;  // bar charts: axis line to category labels
constexpr int kTitleScale = 2, kTextScale = 1;
constexpr double kLineWidth = 2.0, kHighlightWidth = 9.0, kMarkerRadius = 4.0;
constexpr uint32_t kMinWidth = 240, kMinHeight = 180;

void check_size(uint32_t width, uint32_t height) {
    if (width < kMinWidth || height < kMinHeight) {
        throw Error("chart size " + std::to_string(width) + "x" + std::to_string(height) +
                    " is too small (minimum " + std::to_string(kMinWidth) + "x" +
                    std::to_string(kMinHeight) + ")");
    }
}

// ---- text --------------------------------------------------------------------------------

void text_centered(Canvas& c, double cx, int y, std::string_view s, Color color, int scale) {
    c.text(int(std::lround(cx - text_width(s, scale) / 2.0)), y, s, color, scale);
}

// Greedy word wrap to `max_width` pixels; a word longer than that gets a line of its own.
std::vector<std::string> wrap_words(const std::string& text, int max_width, int scale) {
    std::vector<std::string> lines;
    std::istringstream words(text);
    std::string word;
    while (words >> word) {
        if (!lines.empty() && text_width(lines.back() + " " + word, scale) <= max_width) {
            lines.back() += " " + word;
        } else {
            lines.push_back(word);
        }
    }
    return lines;
}

// ---- axes --------------------------------------------------------------------------------

double x_pixel(const Rect& plot, const Axis& axis, double v) {
    return plot.x + axis.fraction(v) * plot.w;
}
double y_pixel(const Rect& plot, const Axis& axis, double v) {
    return plot.y + plot.h - axis.fraction(v) * plot.h;
}
// The pixel column or row a grid line at continuous position `v` goes in.
int grid_index(double v, int start, int length) {
    return std::clamp(int(std::floor(v)), start, start + length - 1);
}

int widest_label(const Axis& axis) {
    int w = 0;
    for (const Tick& t : axis.ticks) w = std::max(w, text_width(t.label, kTextScale));
    return w;
}

void draw_grid(Canvas& c, const Rect& plot, const Axis* x, const Axis& y) {
    // Minor lines first so major ones win where they meet.
    for (bool major : {false, true}) {
        for (const Tick& t : y.ticks) {
            if (t.label.empty() == major) continue;
            int row = grid_index(y_pixel(plot, y, t.value), plot.y, plot.h);
            c.fill_rect(plot.x, row, plot.w, 1, major ? kGrid : kMinorGrid);
        }
        if (!x) continue;
        for (const Tick& t : x->ticks) {
            if (t.label.empty() == major) continue;
            int col = grid_index(x_pixel(plot, *x, t.value), plot.x, plot.w);
            c.fill_rect(col, plot.y, 1, plot.h, major ? kGrid : kMinorGrid);
        }
    }
}

void draw_axis_lines(Canvas& c, const Rect& plot) {
    // Just outside the plot area, so data clipped to the area never covers them.
    c.fill_rect(plot.x - 1, plot.y, 1, plot.h + 1, kAxisColor);
    c.fill_rect(plot.x - 1, plot.y + plot.h, plot.w + 1, 1, kAxisColor);
}

void draw_y_ticks(Canvas& c, const Rect& plot, const Axis& y) {
    for (const Tick& t : y.ticks) {
        int row = grid_index(y_pixel(plot, y, t.value), plot.y, plot.h);
        int len = t.label.empty() ? kMinorTickLength : kTickLength;
        c.fill_rect(plot.x - 1 - len, row, len, 1, kAxisColor);
        if (t.label.empty()) continue;
        int w = text_width(t.label, kTextScale);
        c.text(plot.x - 1 - kTickLength - 4 - w, row - (kGlyphAscent * kTextScale) / 2, t.label,
               kSoftInk, kTextScale);
    }
}

void draw_x_ticks(Canvas& c, const Rect& plot, const Axis& x) {
    // Drop every other label (or more) when neighbours would touch.
    std::vector<double> labelled;
    for (const Tick& t : x.ticks) {
        if (!t.label.empty()) labelled.push_back(x_pixel(plot, x, t.value));
    }
    double spacing = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i < labelled.size(); ++i) {
        spacing = std::min(spacing, labelled[i] - labelled[i - 1]);
    }
    int needed = widest_label(x) + 12;
    int stride = spacing < needed ? int(std::ceil(needed / spacing)) : 1;

    int label_index = 0;
    for (const Tick& t : x.ticks) {
        double px = x_pixel(plot, x, t.value);
        int col = grid_index(px, plot.x, plot.w);
        bool show = !t.label.empty() && label_index++ % stride == 0;
        int len = show ? kTickLength : kMinorTickLength;
        c.fill_rect(col, plot.y + plot.h + 1, 1, len, kAxisColor);
        if (show) {
            text_centered(c, col + 0.5, plot.y + plot.h + 1 + kTickLength + 4, t.label, kSoftInk,
                          kTextScale);
        }
    }
}

// Space the tick labels and axis titles take, for laying out the plot area.
int x_axis_height(const std::string& x_label, int tick_label_lines) {
    int h = 1 + kTickLength + 4 + tick_label_lines * kLineHeight * kTextScale;
    if (!x_label.empty()) h += kGap + text_height(x_label, kTextScale);
    return h;
}
int y_axis_width(const std::string& y_label, const Axis& y) {
    int w = 1 + kTickLength + 4 + widest_label(y);
    if (!y_label.empty()) w += kGap + text_height(y_label, kTextScale);
    return w;
}
int title_height(const std::string& title) {
    return title.empty() ? 6 : text_height(title, kTitleScale) + 12;
}

void draw_titles(Canvas& c, const Rect& plot, const std::string& title, const std::string& x_label,
                 const std::string& y_label) {
    if (!title.empty()) {
        // Centred on the whole image unless that would run off it.
        int w = text_width(title, kTitleScale);
        int x = std::max(kMargin, (c.width() - w) / 2);
        c.text(x, kMargin, title, kInk, kTitleScale);
    }
    if (!x_label.empty()) {
        int y = c.height() - kMargin - text_height(x_label, kTextScale);
        text_centered(c, plot.x + plot.w / 2.0, y, x_label, kInk, kTextScale);
    }
    if (!y_label.empty()) {
        int h = text_width(y_label, kTextScale);
        int y = std::max(kMargin, plot.y + (plot.h - h) / 2);
        c.text_vertical(kMargin, y, y_label, kInk, kTextScale);
    }
}

// ---- markers and legend ------------------------------------------------------------------

enum class Marker { Circle, Square, Triangle, Diamond };

// Colours repeat after 8 series and shapes after 4, so the first 8 pairs are all distinct.
Marker marker_for(std::size_t series) { return Marker(series % 4); }

void fill_marker(Canvas& c, Marker m, double x, double y, double r, Color color) {
    switch (m) {
        case Marker::Circle:
            c.fill_circle(x, y, r, color);
            break;
        case Marker::Square: {
            double s = r * 0.9;
            c.fill_polygon({{x - s, y - s}, {x + s, y - s}, {x + s, y + s}, {x - s, y + s}}, color);
            break;
        }
        case Marker::Triangle:
            c.fill_polygon(
                {{x, y - r * 1.25}, {x + r * 1.15, y + r * 0.8}, {x - r * 1.15, y + r * 0.8}},
                color);
            break;
        case Marker::Diamond: {
            double s = r * 1.3;
            c.fill_polygon({{x, y - s}, {x + s, y}, {x, y + s}, {x - s, y}}, color);
            break;
        }
    }
}

void draw_marker(Canvas& c, Marker m, double x, double y, Color color) {
    // A white rim keeps overlapping markers of different series apart.
    fill_marker(c, m, x, y, kMarkerRadius + 1.5, kWhite);
    fill_marker(c, m, x, y, kMarkerRadius, color);
}

struct LegendEntry {
    enum Kind { SeriesSample, Band, Swatch } kind = SeriesSample;
    std::string label;
    Color color;
    bool line = true, marker = true;
    Marker shape = Marker::Circle;
};

// Pixels dark or saturated enough to be data (grid lines are lighter than this).
int ink_in(const Canvas& c, const Rect& r) {
    int count = 0;
    for (int y = std::max(r.y, 0); y < std::min(r.y + r.h, c.height()); ++y) {
        for (int x = std::max(r.x, 0); x < std::min(r.x + r.w, c.width()); ++x) {
            Color p = c.pixel(x, y);
            count += std::min({p.r, p.g, p.b}) < 215;
        }
    }
    return count;
}

void draw_legend(Canvas& c, const Rect& plot, const std::vector<LegendEntry>& all) {
    std::vector<LegendEntry> entries;
    for (const auto& e : all) {
        if (!e.label.empty()) entries.push_back(e);
    }
    if (entries.empty()) return;
    constexpr int kPad = 8, kRow = 16, kSample = 28, kInset = 8;
    int text_w = 0;
    for (const auto& e : entries) text_w = std::max(text_w, text_width(e.label, kTextScale));
    int w = kPad + kSample + 8 + text_w + kPad;
    int h = 2 * kPad + int(entries.size()) * kRow - (kRow - kGlyphAscent);

    // Of the four inner corners, take the one covering the least data (top right on a tie).
    int left = plot.x + kInset, right = plot.x + plot.w - kInset - w;
    int top = plot.y + kInset, bottom = plot.y + plot.h - kInset - h;
    Rect best{right, top, w, h};
    int best_ink = std::numeric_limits<int>::max();
    for (Rect r : {Rect{right, top, w, h}, Rect{left, top, w, h}, Rect{right, bottom, w, h},
                   Rect{left, bottom, w, h}}) {
        // Data just beside the box counts too, so the box does not end up touching a bar.
        int ink = ink_in(c, {r.x - 6, r.y - 6, r.w + 12, r.h + 12});
        if (ink < best_ink) best = r, best_ink = ink;
    }

    c.fill_rect(best.x, best.y, best.w, best.h, kWhite);
    c.stroke_rect(best.x, best.y, best.w, best.h, kLegendBorder);
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const LegendEntry& e = entries[i];
        int text_y = best.y + kPad + int(i) * kRow;
        double cy = text_y + kGlyphAscent / 2.0;
        double x0 = best.x + kPad, x1 = x0 + kSample;
        switch (e.kind) {
            case LegendEntry::Band:
                c.line(x0 + 3, cy, x1 - 3, cy, e.color, kHighlightWidth);
                break;
            case LegendEntry::Swatch:
                c.fill_rect(int(x0) + 7, text_y - 2, 14, 11, e.color);
                break;
            case LegendEntry::SeriesSample:
                if (e.line) c.line(x0, cy, x1, cy, e.color, kLineWidth);
                if (e.marker) draw_marker(c, e.shape, (x0 + x1) / 2, cy, e.color);
                break;
        }
        c.text(int(x1) + 8, text_y, e.label, kInk, kTextScale);
    }
}

// ---- line chart --------------------------------------------------------------------------

bool usable(double v, bool log) { return std::isfinite(v) && (!log || v > 0); }

struct Extent {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
};

int target_ticks(int pixels, int per_tick) { return std::max(3, pixels / per_tick); }

}  // namespace

Color palette_color(std::size_t i) {
    // Okabe & Ito's colour-blind-safe set, reordered so the first few contrast most on white;
    // their yellow is last because it is faint on white.
    static constexpr Color kPalette[] = {
        {0, 114, 178, 255},    // blue
        {213, 94, 0, 255},     // vermillion
        {0, 158, 115, 255},    // bluish green
        {204, 121, 167, 255},  // reddish purple
        {230, 159, 0, 255},    // orange
        {86, 180, 233, 255},   // sky blue
        {0, 0, 0, 255},        // black
        {240, 228, 66, 255},   // yellow
    };
    return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

Canvas draw_line_chart(const Chart& chart, uint32_t width, uint32_t height) {
    check_size(width, height);
    Extent xr, yr;
    for (const Series& s : chart.series) {
        if (s.x.size() != s.y.size()) {
            throw Error("chart series '" + s.label + "' has " + std::to_string(s.x.size()) +
                        " x values but " + std::to_string(s.y.size()) + " y values");
        }
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (usable(s.x[i], chart.log_x) && usable(s.y[i], chart.log_y)) {
                xr.add(s.x[i]), yr.add(s.y[i]);
            }
        }
    }
    for (auto [x, y] : chart.highlight_polyline) {
        if (usable(x, chart.log_x) && usable(y, chart.log_y)) xr.add(x), yr.add(y);
    }
    int w = int(width), h = int(height);
    Axis ax = make_axis(xr.lo, xr.hi, {chart.log_x, 0.05, false, target_ticks(w, 130)});
    Axis ay = make_axis(yr.lo, yr.hi, {chart.log_y, 0.06, false, target_ticks(h, 90)});

    int left = kMargin + y_axis_width(chart.y_label, ay);
    int top = kMargin + title_height(chart.title);
    int bottom = kMargin + x_axis_height(chart.x_label, 1);
    int right = kMargin + 16;  // room for half of the last x tick label
    Rect plot{left, top, w - left - right, h - top - bottom};

    Canvas c(width, height);
    draw_grid(c, plot, &ax, ay);

    auto to_pixel = [&](double x, double y) {
        return std::pair{x_pixel(plot, ax, x), y_pixel(plot, ay, y)};
    };
    c.clip = plot;
    std::vector<std::pair<double, double>> band;
    for (auto [x, y] : chart.highlight_polyline) {
        if (usable(x, chart.log_x) && usable(y, chart.log_y)) band.push_back(to_pixel(x, y));
    }
    if (!band.empty()) c.polyline(band, kHighlight, kHighlightWidth);

    // All lines before any markers, so no line crosses over another series' marker.
    for (std::size_t si = 0; si < chart.series.size(); ++si) {
        const Series& s = chart.series[si];
        if (!s.lines) continue;
        std::vector<std::pair<double, double>> run;  // consecutive drawable points
        for (std::size_t i = 0; i <= s.x.size(); ++i) {
            bool ok = i < s.x.size() && usable(s.x[i], chart.log_x) && usable(s.y[i], chart.log_y);
            if (ok) run.push_back(to_pixel(s.x[i], s.y[i]));
            if ((!ok || i == s.x.size()) && run.size() > 1) {
                c.polyline(run, palette_color(si), kLineWidth);
            }
            if (!ok) run.clear();
        }
    }
    for (std::size_t si = 0; si < chart.series.size(); ++si) {
        const Series& s = chart.series[si];
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!usable(s.x[i], chart.log_x) || !usable(s.y[i], chart.log_y)) continue;
            auto [px, py] = to_pixel(s.x[i], s.y[i]);
            if (s.markers) draw_marker(c, marker_for(si), px, py, palette_color(si));
            if (i < s.point_labels.size() && !s.point_labels[i].empty()) {
                // Above right of the point, flipped left or below near the plot's edges.
                const std::string& label = s.point_labels[i];
                int tw = text_width(label, kTextScale);
                int tx = int(px) + 7, ty = int(py) - 7 - kGlyphAscent;
                if (tx + tw > plot.x + plot.w) tx = int(px) - 7 - tw;
                if (ty < plot.y) ty = int(py) + 7;
                c.text(tx, ty, label, kSoftInk, kTextScale);
            }
        }
    }
    c.clip = {0, 0, w, h};

    draw_axis_lines(c, plot);
    draw_y_ticks(c, plot, ay);
    draw_x_ticks(c, plot, ax);
    draw_titles(c, plot, chart.title, chart.x_label, chart.y_label);

    std::vector<LegendEntry> legend;
    if (!band.empty()) {
        legend.push_back({LegendEntry::Band, chart.highlight_label, kHighlight});
    }
    for (std::size_t si = 0; si < chart.series.size(); ++si) {
        const Series& s = chart.series[si];
        legend.push_back({LegendEntry::SeriesSample, s.label, palette_color(si), s.lines, s.markers,
                          marker_for(si)});
    }
    draw_legend(c, plot, legend);
    return c;
}

// ---- bar chart ---------------------------------------------------------------------------

Canvas draw_bar_chart(const BarChart& chart, uint32_t width, uint32_t height) {
    check_size(width, height);
    std::size_t groups = std::max(chart.groups.size(), chart.values.size());
    std::size_t bars = chart.bar_labels.size();
    Extent yr;
    for (const auto& group : chart.values) {
        bars = std::max(bars, group.size());
        for (double v : group) {
            if (usable(v, chart.log_y)) yr.add(v);
        }
    }
    bool has_reference = chart.reference_line && usable(*chart.reference_line, chart.log_y);
    if (has_reference) yr.add(*chart.reference_line);
    int w = int(width), h = int(height);
    // Bars measure from zero, so a linear axis always shows it; on a log axis there is no
    // zero and the bars rise from the bottom.
    Axis ay = make_axis(yr.lo, yr.hi, {chart.log_y, 0.08, !chart.log_y, target_ticks(h, 90)});

    // Group labels wrap to their slot; the tallest one sets the bottom margin.
    int left = kMargin + y_axis_width(chart.y_label, ay);
    int right = kMargin;
    int slot_w = groups ? (w - left - right) / int(groups) : 0;
    std::vector<std::vector<std::string>> group_lines(groups);
    std::size_t label_lines = 1;
    for (std::size_t g = 0; g < groups && g < chart.groups.size(); ++g) {
        group_lines[g] = wrap_words(chart.groups[g], slot_w - 6, kTextScale);
        if (group_lines[g].size() > 3) group_lines[g].resize(3);
        label_lines = std::max(label_lines, group_lines[g].size());
    }
    int top = kMargin + title_height(chart.title);
    int bottom = kMargin + 1 + kGroupLabelGap + int(label_lines) * kLineHeight * kTextScale;
    Rect plot{left, top, w - left - right, h - top - bottom};

    Canvas c(width, height);
    draw_grid(c, plot, nullptr, ay);

    double base = chart.log_y ? plot.y + plot.h : y_pixel(plot, ay, 0.0);
    double group_w = groups ? double(plot.w) / double(groups) : 0;
    double bar_slot = bars ? group_w * 0.8 / double(bars) : 0;
    double bar_gap = std::min(3.0, bar_slot * 0.15);
    c.clip = plot;
    struct ValueLabel {
        std::string text;
        double x;
        int y;
    };
    std::vector<ValueLabel> value_labels;
    for (std::size_t g = 0; g < chart.values.size(); ++g) {
        double x0 = plot.x + group_w * double(g) + group_w * 0.1;
        for (std::size_t b = 0; b < chart.values[g].size(); ++b) {
            double v = chart.values[g][b];
            if (!usable(v, chart.log_y)) continue;
            double top_px = y_pixel(plot, ay, v);
            double bx0 = x0 + bar_slot * double(b) + bar_gap / 2;
            double bx1 = x0 + bar_slot * double(b + 1) - bar_gap / 2;
            int ix0 = int(std::lround(bx0)), ix1 = std::max(int(std::lround(bx1)), ix0 + 1);
            int iy0 = int(std::lround(std::min(top_px, base)));
            int iy1 = int(std::lround(std::max(top_px, base)));
            c.fill_rect(ix0, iy0, ix1 - ix0, std::max(iy1 - iy0, 1), palette_color(b));
            if (chart.value_labels) {
                std::string text = format_value(v);
                if (text_width(text, kTextScale) <= bar_slot - 2) {
                    int ty = v >= 0 || chart.log_y ? iy0 - 4 - kGlyphAscent : iy1 + 4;
                    value_labels.push_back({text, (bx0 + bx1) / 2, ty});
                }
            }
        }
    }
    // After all bars, so no neighbouring bar covers a label.
    for (const auto& label : value_labels) {
        text_centered(c, label.x, label.y, label.text, kSoftInk, kTextScale);
    }
    if (!chart.log_y && ay.lo < 0) c.fill_rect(plot.x, int(base), plot.w, 1, kAxisColor);

    if (has_reference) {
        int row = grid_index(y_pixel(plot, ay, *chart.reference_line), plot.y, plot.h);
        for (int x = plot.x; x < plot.x + plot.w; x += 12) c.fill_rect(x, row - 1, 7, 2, kInk);
        if (!chart.reference_label.empty()) {
            // On a white patch at the right end, above the line (below it near the top).
            int tw = text_width(chart.reference_label, kTextScale);
            int tx = plot.x + plot.w - 8 - tw;
            int ty = row - 1 - 6 - kGlyphAscent;
            if (ty < plot.y + 2) ty = row + 1 + 6;
            c.fill_rect(tx - 3, ty - 3, tw + 6, kGlyphAscent + 6, kWhite);
            c.text(tx, ty, chart.reference_label, kInk, kTextScale);
        }
    }
    c.clip = {0, 0, w, h};

    draw_axis_lines(c, plot);
    draw_y_ticks(c, plot, ay);
    for (std::size_t g = 0; g < groups; ++g) {
        double cx = plot.x + group_w * (double(g) + 0.5);
        for (std::size_t l = 0; l < group_lines[g].size(); ++l) {
            int y = plot.y + plot.h + 1 + kGroupLabelGap + int(l) * kLineHeight * kTextScale;
            text_centered(c, cx, y, group_lines[g][l], kInk, kTextScale);
        }
    }
    draw_titles(c, plot, chart.title, "", chart.y_label);

    std::vector<LegendEntry> legend;
    for (std::size_t b = 0; b < chart.bar_labels.size(); ++b) {
        legend.push_back({LegendEntry::Swatch, chart.bar_labels[b], palette_color(b)});
    }
    draw_legend(c, plot, legend);
    return c;
}

void render_line_chart(const Chart& chart, const std::string& png_path, uint32_t width,
                       uint32_t height) {
    write_png_rgba8(png_path, draw_line_chart(chart, width, height).image);
}

void render_bar_chart(const BarChart& chart, const std::string& png_path, uint32_t width,
                      uint32_t height) {
    write_png_rgba8(png_path, draw_bar_chart(chart, width, height).image);
}

}  // namespace voltex
