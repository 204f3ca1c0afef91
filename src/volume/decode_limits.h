// How far compressed image data may expand when decoded, for readers that allocate from the
// dimensions a header claims (DICOM, TIFF).
//
// For uncompressed data the file's length proves the claim. For compressed data only a ratio
// can: real CT and MRI slices compress 2:1 to 20:1 losslessly, and even a blank slice stays
// under a few hundred to one, so 1000:1 (plus 16 MiB that any image may take) lets every real
// file through while a 1 KiB file cannot make voltex allocate gigabytes.
#pragma once
#include <cstdint>
#include <string>

#include "util/error.h"

namespace voltex {

constexpr uint64_t kMaxDecodeRatio = 1000;
constexpr uint64_t kDecodeSlackBytes = uint64_t(16) << 20;

// Throws voltex::Error "SOURCE: ..." if `decoded` bytes cannot come from `stored` bytes.
inline void check_decoded_size(uint64_t decoded, uint64_t stored, const std::string& source) {
    if (decoded > kDecodeSlackBytes && decoded / kMaxDecodeRatio > stored) {
        throw file_error(source, "the header claims " + std::to_string(decoded) +
                                     " bytes of decoded pixels from " + std::to_string(stored) +
                                     " stored bytes, more than 1000:1; the size fields lie");
    }
}

}  // namespace voltex
