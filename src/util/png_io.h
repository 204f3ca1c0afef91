// PNG files in and out, always as 8-bit RGBA in memory.
//
// Charts, render-test references and diff images all go through here. Writes are atomic: the
// target is either the complete new image or left as it was, so an interrupted benchmark
// never leaves a truncated PNG behind for the next comparison to trip on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace voltex {

// Rows top to bottom, pixels left to right, 4 bytes (R, G, B, A) per pixel, no padding.
struct Rgba8Image {
    uint32_t width = 0, height = 0;
    std::vector<uint8_t> rgba;  // width * height * 4 bytes
};

// Writes `rgba` (width * height * 4 bytes, layout as Rgba8Image) to `path`. The PNG is
// encoded in memory, written to "PATH.tmp-<random>" beside the target and renamed over it.
// Throws voltex::Error("PATH: ...") on any failure; the temporary file is then removed and
// an existing file at `path` is untouched.
void write_png_rgba8(const std::string& path, uint32_t width, uint32_t height, const uint8_t* rgba);
void write_png_rgba8(const std::string& path, const Rgba8Image& image);

// Reads any PNG (grey, palette, RGB, with or without alpha, 1..16 bits, interlaced or not) as
// 8-bit RGBA; missing alpha becomes 255 and 16-bit samples are scaled to 8 bits. No gamma
// conversion: sample values are returned as stored. Throws voltex::Error("PATH: ...") for
// files that are missing, not PNG, or corrupt.
Rgba8Image read_png_rgba8(const std::string& path);

}  // namespace voltex
