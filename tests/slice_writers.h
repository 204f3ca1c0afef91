// Writers of DICOM and TIFF slice files for tests and fuzz seeds, with the same libraries the
// readers use (GDCM, libtiff), so a test builds a series from real voxels and reads it back.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gdcm {
class DataSet;
}

namespace voltex::test {

struct DicomSliceSpec {
    uint32_t columns = 0, rows = 0;
    std::vector<int32_t> stored;  // rows*columns stored values, x fastest
    unsigned samples = 1;         // 3: RGB (stored holds rows*columns*3 values)
    int bits_allocated = 16, bits_stored = 16;
    bool is_signed = true;
    std::array<double, 3> position{0, 0, 0};
    std::array<double, 6> orientation{1, 0, 0, 0, 1, 0};
    std::array<double, 2> pixel_spacing{1, 1};  // between rows, between columns
    double slope = 1, intercept = 0;
    std::string series_uid = "1.2.826.0.1.3680043.2.1125.1";
    std::string series_description = "test series";
    int series_number = 1, instance_number = 1;
    // A DICOM transfer syntax UID; the default is explicit VR little endian.
    std::string transfer_syntax = "1.2.840.10008.1.2.1";
    std::function<void(gdcm::DataSet&)> edit;  // last changes before writing
};

// Writes one CT Image Storage file; fails the current test if GDCM cannot.
void write_dicom_slice(const std::string& path, const DicomSliceSpec& spec);

struct TiffPage {
    uint32_t width = 0, height = 0;
    int bits = 8;          // 8, 16 or 32
    int sample_format = 1; // 1 uint, 2 int, 3 float
    std::vector<double> values;  // width*height, x fastest, top row first
    int samples = 1;
};

struct TiffOptions {
    int compression = 1;   // libtiff COMPRESSION_* (1 none, 5 LZW, 8 deflate)
    uint32_t tile = 0;     // 0: strips; else tile width and height (multiple of 16)
};

// Writes the pages into one TIFF file (one page: a slice; several: a multi-page stack).
void write_tiff(const std::string& path, const std::vector<TiffPage>& pages, const TiffOptions& options = {});

}  // namespace voltex::test
