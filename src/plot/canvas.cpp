#include "plot/canvas.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "plot/bitmap_font.h"

namespace voltex {
namespace {

// Squared distance from (px, py) to the segment (x0, y0)-(x1, y1).
double distance_sq_to_segment(double px, double py, double x0, double y0, double x1, double y1) {
    double dx = x1 - x0, dy = y1 - y0;
    double len_sq = dx * dx + dy * dy;
    double t = len_sq > 0 ? std::clamp(((px - x0) * dx + (py - y0) * dy) / len_sq, 0.0, 1.0) : 0;
    double ex = x0 + t * dx - px, ey = y0 + t * dy - py;
    return ex * ex + ey * ey;
}

bool inside_polygon(const std::vector<std::pair<double, double>>& pts, double x, double y) {
    bool inside = false;
    for (std::size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++) {
        auto [xi, yi] = pts[i];
        auto [xj, yj] = pts[j];
        if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) inside = !inside;
    }
    return inside;
}

int floor_int(double v) { return int(std::floor(v)); }
int ceil_int(double v) { return int(std::ceil(v)); }

}  // namespace

Canvas::Canvas(uint32_t width, uint32_t height, Color background)
    : image{width, height, std::vector<uint8_t>(std::size_t(width) * height * 4)},
      clip{0, 0, int(width), int(height)} {
    for (std::size_t i = 0; i < image.rgba.size(); i += 4) {
        image.rgba[i] = background.r;
        image.rgba[i + 1] = background.g;
        image.rgba[i + 2] = background.b;
        image.rgba[i + 3] = background.a;
    }
}

Color Canvas::pixel(int x, int y) const {
    if (x < 0 || y < 0 || x >= width() || y >= height()) return {0, 0, 0, 0};
    const uint8_t* p = &image.rgba[(std::size_t(y) * image.width + x) * 4];
    return {p[0], p[1], p[2], p[3]};
}

void Canvas::blend(int x, int y, Color c, double coverage) {
    if (!clip.contains(x, y) || x >= width() || y >= height() || x < 0 || y < 0) return;
    double alpha = std::clamp(coverage, 0.0, 1.0) * c.a / 255.0;
    if (alpha <= 0) return;
    uint8_t* p = &image.rgba[(std::size_t(y) * image.width + x) * 4];
    const uint8_t src[3] = {c.r, c.g, c.b};
    for (int i = 0; i < 3; ++i) {
        p[i] = static_cast<uint8_t>(std::lround(src[i] * alpha + p[i] * (1 - alpha)));
    }
}

void Canvas::fill_rect(int x, int y, int w, int h, Color c) {
    int x0 = std::max({x, clip.x, 0}), x1 = std::min({x + w, clip.x + clip.w, width()});
    int y0 = std::max({y, clip.y, 0}), y1 = std::min({y + h, clip.y + clip.h, height()});
    for (int py = y0; py < y1; ++py) {
        for (int px = x0; px < x1; ++px) blend(px, py, c);
    }
}

void Canvas::stroke_rect(int x, int y, int w, int h, Color c, int thickness) {
    int t = std::min({thickness, w / 2, h / 2});
    if (t <= 0) return fill_rect(x, y, w, h, c);
    fill_rect(x, y, w, t, c);
    fill_rect(x, y + h - t, w, t, c);
    fill_rect(x, y + t, t, h - 2 * t, c);
    fill_rect(x + w - t, y + t, t, h - 2 * t, c);
}

void Canvas::line(double x0, double y0, double x1, double y1, Color c, double width) {
    polyline({{x0, y0}, {x1, y1}}, c, width);
}

void Canvas::polyline(const std::vector<std::pair<double, double>>& points, Color c, double width) {
    // Coverage falls off linearly over the one pixel at the line's edge: a cheap stand-in
    // for exact area coverage that looks the same at chart scales. The nearest distance to
    // the whole polyline is found first and blended once, so joints are not drawn twice.
    if (points.empty()) return;
    double half = width / 2, reach = half + 1;
    double minx = points[0].first, maxx = minx, miny = points[0].second, maxy = miny;
    for (auto [x, y] : points) {
        minx = std::min(minx, x), maxx = std::max(maxx, x);
        miny = std::min(miny, y), maxy = std::max(maxy, y);
    }
    int bx0 = std::max(floor_int(minx - reach), clip.x);
    int bx1 = std::min(ceil_int(maxx + reach), clip.x + clip.w);
    int by0 = std::max(floor_int(miny - reach), clip.y);
    int by1 = std::min(ceil_int(maxy + reach), clip.y + clip.h);
    if (bx0 >= bx1 || by0 >= by1) return;
    int bw = bx1 - bx0;
    std::vector<double> nearest_sq(std::size_t(bw) * (by1 - by0), reach * reach);
    // A single point is a zero-length segment: a round dot.
    std::size_t segments = std::max<std::size_t>(points.size() - 1, 1);
    for (std::size_t i = 0; i < segments; ++i) {
        auto [ax, ay] = points[i];
        auto [cx, cy] = points[std::min(i + 1, points.size() - 1)];
        int sx0 = std::max(floor_int(std::min(ax, cx) - reach), bx0);
        int sx1 = std::min(ceil_int(std::max(ax, cx) + reach), bx1);
        int sy0 = std::max(floor_int(std::min(ay, cy) - reach), by0);
        int sy1 = std::min(ceil_int(std::max(ay, cy) + reach), by1);
        for (int py = sy0; py < sy1; ++py) {
            for (int px = sx0; px < sx1; ++px) {
                double& d = nearest_sq[std::size_t(py - by0) * bw + (px - bx0)];
                d = std::min(d, distance_sq_to_segment(px + 0.5, py + 0.5, ax, ay, cx, cy));
            }
        }
    }
    for (int py = by0; py < by1; ++py) {
        for (int px = bx0; px < bx1; ++px) {
            double d = std::sqrt(nearest_sq[std::size_t(py - by0) * bw + (px - bx0)]);
            double coverage = half + 0.5 - d;
            if (coverage > 0) blend(px, py, c, coverage);
        }
    }
}

void Canvas::fill_circle(double cx, double cy, double radius, Color c) {
    int x0 = floor_int(cx - radius - 1), x1 = ceil_int(cx + radius + 1);
    int y0 = floor_int(cy - radius - 1), y1 = ceil_int(cy + radius + 1);
    for (int py = y0; py < y1; ++py) {
        for (int px = x0; px < x1; ++px) {
            double d = std::hypot(px + 0.5 - cx, py + 0.5 - cy);
            double coverage = radius + 0.5 - d;
            if (coverage > 0) blend(px, py, c, coverage);
        }
    }
}

void Canvas::fill_polygon(const std::vector<std::pair<double, double>>& points, Color c) {
    if (points.size() < 3) return;
    double minx = points[0].first, maxx = minx, miny = points[0].second, maxy = miny;
    for (auto [x, y] : points) {
        minx = std::min(minx, x), maxx = std::max(maxx, x);
        miny = std::min(miny, y), maxy = std::max(maxy, y);
    }
    int x0 = std::max(floor_int(minx), clip.x), x1 = std::min(ceil_int(maxx), clip.x + clip.w);
    int y0 = std::max(floor_int(miny), clip.y), y1 = std::min(ceil_int(maxy), clip.y + clip.h);
    constexpr int kSub = 4;
    for (int py = y0; py < y1; ++py) {
        for (int px = x0; px < x1; ++px) {
            int hits = 0;
            for (int sy = 0; sy < kSub; ++sy) {
                for (int sx = 0; sx < kSub; ++sx) {
                    hits += inside_polygon(points, px + (sx + 0.5) / kSub, py + (sy + 0.5) / kSub);
                }
            }
            if (hits) blend(px, py, c, double(hits) / (kSub * kSub));
        }
    }
}

void Canvas::text(int x, int y, std::string_view s, Color c, int scale) {
    int cx = x, cy = y;
    for (char ch : s) {
        if (ch == '\n') {
            cx = x;
            cy += kLineHeight * scale;
            continue;
        }
        for (int row = 0; row < kGlyphRows; ++row) {
            for (int col = 0; col < kGlyphWidth; ++col) {
                if (glyph_pixel(ch, col, row)) {
                    fill_rect(cx + col * scale, cy + row * scale, scale, scale, c);
                }
            }
        }
        cx += kGlyphAdvance * scale;
    }
}

void Canvas::text_vertical(int x, int y, std::string_view s, Color c, int scale) {
    // Turning anticlockwise maps a glyph's (column, row) to (row, -column): text that ran
    // rightwards now runs upwards from the bottom of the box.
    int bottom = y + text_width(s, scale) - 1;
    int line_x = x, along = 0;
    for (char ch : s) {
        if (ch == '\n') {
            line_x += kLineHeight * scale;
            along = 0;
            continue;
        }
        for (int row = 0; row < kGlyphRows; ++row) {
            for (int col = 0; col < kGlyphWidth; ++col) {
                if (glyph_pixel(ch, col, row)) {
                    fill_rect(line_x + row * scale, bottom - (along + col + 1) * scale + 1, scale,
                              scale, c);
                }
            }
        }
        along += kGlyphAdvance;
    }
}

}  // namespace voltex
