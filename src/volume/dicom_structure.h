// A bounds check of a DICOM Part 10 file's element structure, done before GDCM parses it.
//
// GDCM sizes each element's buffer from the length the file declares, before reading it, and
// Debian builds it with assertions on; so a 300-byte file that claims a 4 GiB element, or
// nests sequences without end, would exhaust memory or abort the program inside GDCM. This
// walk reads only tags and lengths: every length must fit in its file, sequence or item,
// nesting is bounded, and the transfer syntax must be one voltex hands on to GDCM.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace voltex {

struct DicomStructure {
    std::string transfer_syntax;   // (0002,0010), without padding
    bool encapsulated = false;     // compressed pixel data in fragments (JPEG, RLE, ...)
    bool has_pixel_data = false;   // a top-level (7FE0,0010) element
    uint64_t pixel_data_bytes = 0; // its length; encapsulated: the sum of its fragments
    // Encapsulated: where each fragment after the basic offset table lies in the file (offset,
    // length); together, in order, they hold the one frame's codestream.
    std::vector<std::array<std::size_t, 2>> fragments;
};

// True if `bytes` start with a 128-byte preamble and "DICM" (a DICOM Part 10 file).
bool has_dicom_magic(std::span<const uint8_t> bytes);

// Walks the whole file. Throws voltex::Error "SOURCE: problem" (naming the element and byte
// offset) for a missing magic, a length past the end of its container, a sequence or item
// without its delimiter, nesting deeper than 16, an invalid VR, or an unsupported transfer
// syntax (deflated, video, or unknown).
DicomStructure check_dicom_structure(std::span<const uint8_t> bytes, const std::string& source);

}  // namespace voltex
