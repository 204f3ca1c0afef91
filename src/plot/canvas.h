// Canvas: an RGBA8 image with the few drawing operations charts need (and that test or viewer
// code can reuse for overlays): pixels, rectangles, anti-aliased lines, circles and polygons,
// and text in the built-in bitmap font.
//
// Coordinates are pixels, x to the right and y down; pixel (x, y) covers the square
// [x, x+1) x [y, y+1), so a line from (10, 10.5) to (20, 10.5) lights row 10 exactly. Every
// operation is clipped to `clip`. Colours with alpha below 255 are blended over what is
// already there; the canvas's own alpha is left as it is.
#pragma once
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "util/png_io.h"

namespace voltex {

struct Color {
    uint8_t r = 0, g = 0, b = 0, a = 255;
    bool operator==(const Color&) const = default;
};

struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
    bool contains(int px, int py) const { return px >= x && px < x + w && py >= y && py < y + h; }
};

struct Canvas {
    Rgba8Image image;
    Rect clip;  // drawing outside this is discarded; the whole image after construction

    Canvas(uint32_t width, uint32_t height, Color background = {255, 255, 255, 255});

    int width() const { return int(image.width); }
    int height() const { return int(image.height); }
    Color pixel(int x, int y) const;  // {0,0,0,0} outside the image

    // Blends `c` over pixel (x, y) with its alpha scaled by `coverage` (0..1).
    void blend(int x, int y, Color c, double coverage = 1.0);

    void fill_rect(int x, int y, int w, int h, Color c);
    void stroke_rect(int x, int y, int w, int h, Color c, int thickness = 1);

    // Anti-aliased, round-capped line `width` pixels wide.
    void line(double x0, double y0, double x1, double y1, Color c, double width = 1.0);
    // Connected line through `points`; joints are round.
    void polyline(const std::vector<std::pair<double, double>>& points, Color c,
                  double width = 1.0);
    void fill_circle(double cx, double cy, double radius, Color c);  // anti-aliased
    // Any simple polygon (even-odd fill), anti-aliased by 4x4 supersampling.
    void fill_polygon(const std::vector<std::pair<double, double>>& points, Color c);

    // Text in the bitmap font with (x, y) the top-left corner of the first character cell;
    // '\n' starts a new line. `scale` multiplies every font pixel (1 or 2 in practice).
    void text(int x, int y, std::string_view s, Color c, int scale = 1);
    // The same text turned 90 degrees anticlockwise, reading upwards, as for a y-axis label.
    // (x, y) is the top-left of its bounding box, which is text_height() wide and
    // text_width() tall.
    void text_vertical(int x, int y, std::string_view s, Color c, int scale = 1);
};

}  // namespace voltex
