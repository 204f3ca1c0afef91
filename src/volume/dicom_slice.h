// One DICOM image file (one slice of a series): the header fields a volume needs and,
// when asked, its pixels with the rescale applied. Parsing and decoding are GDCM's; every
// field voltex relies on is validated here, so the series reader works with checked numbers.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace voltex {

struct DicomSlice {
    std::string source;             // file, for messages
    std::string transfer_syntax;
    bool has_pixel_data = false;    // false: not an image (DICOMDIR, report, ...); nothing below
                                    // is checked then
    std::string series_uid;         // SeriesInstanceUID (0020,000E); empty if missing
    std::string series_description; // (0008,103E)
    std::string modality;           // (0008,0060)
    std::optional<int64_t> series_number;    // (0020,0011)
    std::optional<int64_t> instance_number;  // (0020,0013)
    uint32_t rows = 0, columns = 0;
    int bits_allocated = 0, bits_stored = 0; // 8 or 16; 1..bits_allocated
    bool is_signed = false;                  // PixelRepresentation (0028,0103) 1
    std::optional<std::array<double, 6>> orientation;  // ImageOrientationPatient: row, column
    std::optional<std::array<double, 3>> position;     // ImagePositionPatient (mm)
    std::optional<std::array<double, 2>> pixel_spacing; // PixelSpacing: between rows, columns
    double slope = 1, intercept = 0;        // RescaleSlope / RescaleIntercept
    std::vector<float> values;              // rows*columns, x fastest, stored values (masked,
                                            // sign-extended, not rescaled); filled only when
                                            // pixels are decoded
};

// Parses one Part 10 file held in memory. With `decode_pixels`, also decodes its pixels (the
// stored values; value = stored * slope + intercept). Throws voltex::Error "SOURCE: problem" naming
// the DICOM field for anything voltex does not read: colour or multi-frame images, bit depths
// other than 8 and 16, pixel data shorter than Rows x Columns, and what
// check_dicom_structure() rejects.
DicomSlice read_dicom_slice(std::span<const uint8_t> bytes, const std::string& source,
                            bool decode_pixels);

}  // namespace voltex
