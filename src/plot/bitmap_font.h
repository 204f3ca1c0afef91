// A small bitmap font built into the program, so charts need no font files from the system.
//
// Every printable ASCII character (32..126) is a 5x9 glyph: 7 rows above the baseline and 2
// rows for descenders. Glyphs are drawn in a 6x11 cell (one column and two rows of spacing),
// scaled by a whole number (1x for tick labels, 2x for titles). Any other byte is drawn as a
// hollow box so a missing character is visible rather than silently dropped.
#pragma once
#include <string_view>

namespace voltex {

constexpr int kGlyphWidth = 5;    // pixels per glyph row, at scale 1
constexpr int kGlyphRows = 9;     // pixel rows per glyph, descender included
constexpr int kGlyphAscent = 7;   // rows above the baseline (capital height)
constexpr int kGlyphAdvance = 6;  // horizontal step from one character to the next
constexpr int kLineHeight = 11;   // vertical step from one text line to the next

// Whether the glyph for `c` has its pixel at column `col` (0..4), row `row` (0..8) lit.
// Out-of-range columns and rows are unlit.
bool glyph_pixel(char c, int col, int row);

// Size in pixels of `text` drawn at `scale`; '\n' starts a new line. An empty string is 0 wide
// and one line high.
int text_width(std::string_view text, int scale = 1);
int text_height(std::string_view text, int scale = 1);

}  // namespace voltex
