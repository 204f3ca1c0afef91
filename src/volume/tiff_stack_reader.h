// TIFF stacks, the other common export of industrial CT: a folder of grayscale TIFF slices
// (or one multi-page TIFF), read as one Volume with libtiff.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "volume/volume.h"

namespace voltex {

// True for the TIFF and BigTIFF signatures ("II*\0", "MM\0*", "II+\0", "MM\0+").
bool has_tiff_magic(std::span<const uint8_t> bytes);

// "slice2" before "slice10": runs of digits compare as numbers, the rest byte by byte.
bool natural_less(const std::string& a, const std::string& b);

// Folder `path`: every TIFF file in it (by content, not name), in natural name order, each
// page a slice. File `path`: its pages. Pages must be one-sample 8- or 16-bit integers
// (unsigned or signed) or 32-bit floats, min-is-black, and all of one size and type. TIFF has
// no reliable voxel size, so `spacing` (--raw-spacing) gives it. Throws voltex::Error
// "FILE: problem" naming the TIFF tag for anything else.
Volume read_tiff_stack(const std::string& path, const std::array<double, 3>& spacing);

// The pages of one TIFF file held in memory, as slices of a volume (spacing 1).
Volume read_tiff_pages(std::span<const uint8_t> bytes, const std::string& source);

}  // namespace voltex
