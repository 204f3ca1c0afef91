// Pass or fail for an image against its expected (golden) image under tolerances a user
// states: what `voltex compare`, `voltex render --golden` and `voltex regress` all decide with.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {

// The defaults demand identical R, G, B: renders on one Mesa version are byte-identical
// across runs and thread counts, so any difference there is a real change. Tolerances are
// for comparing across drivers or Mesa versions.
struct ImageTolerance {
    double max_diff = 0;      // a pixel is "over" when any channel differs by more (0..255)
    double max_fraction = 0;  // fraction of pixels allowed over max_diff (0..1)
    std::optional<double> min_psnr;  // dB; none: PSNR is reported but not judged
};

// Throws voltex::Error if a tolerance is out of range, naming the field as `prefix` + "max" +
// `sep` + "diff": "--max-diff" for an option, "suite.json: cases[0].tolerance.max_diff" for JSON.
void check_tolerance(const ImageTolerance& t, const std::string& prefix, char sep);

struct ImageVerdict {
    bool pass = false;
    bool same_size = false;
    uint32_t expected_width = 0, expected_height = 0, actual_width = 0, actual_height = 0;
    ImageDiff diff;  // actual minus expected; only filled in when same_size
    ImageTolerance tolerance;
    // One line without the file names, e.g. "1 pixel(s) (0.0004%) over max-diff 2, max 50,
    // PSNR 71.2 dB (tolerance psnr >= 40)", or "sizes differ: expected 512x512, actual 64x64".
    std::string summary;
};

ImageVerdict judge_images(const Rgba8Image& expected, const Rgba8Image& actual,
                          const ImageTolerance& tolerance);

// "PASS" or "FAIL".
inline const char* verdict_word(const ImageVerdict& v) { return v.pass ? "PASS" : "FAIL"; }

// PSNR as text: "71.2 dB", or "inf" for identical images.
std::string psnr_text(double psnr);

}  // namespace voltex
