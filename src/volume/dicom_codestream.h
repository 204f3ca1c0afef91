// The frame header of compressed DICOM pixel data, checked against the DICOM header before
// GDCM decodes it.
//
// GDCM's JPEG, JPEG-LS, JPEG 2000 and RLE paths size their output from Rows x Columns but let
// the codec write the image its own header describes; a codestream that claims a larger image
// than the DICOM header overflows that buffer (found by fuzz_dicom: a JPEG 2000 SIZ of
// 16 x 17680 pixels in a 16 x 16 file). So the two must agree before decoding starts; and
// since GDCM's JPEG path hangs or asserts on streams that are malformed in other ways, JPEG
// streams are walked to their end.
#pragma once
#include <cstdint>
#include <span>
#include <string>

namespace voltex {

// `codestream`: the fragments of encapsulated pixel data, joined; `transfer_syntax`: its UID.
// Throws voltex::Error "SOURCE: ..." unless the codestream's frame header (JPEG and JPEG-LS
// SOF, JPEG 2000 SIZ, RLE segment table) describes one grayscale image of exactly
// `columns` x `rows` with at most `bits_allocated` bits per sample, and, for JPEG and JPEG-LS,
// unless its markers are well formed up to a final EOI.
void check_codestream(std::span<const uint8_t> codestream, const std::string& transfer_syntax,
                      uint32_t columns, uint32_t rows, int bits_allocated, const std::string& source);

}  // namespace voltex
