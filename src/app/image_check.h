// What compare, render --golden and regress share: the tolerance and diff-image options,
// the one-line verdict and the verdict as JSON.
#pragma once
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/cli_args.h"
#include "util/image_verdict.h"

namespace voltex {

// --max-diff N --max-fraction F --psnr DB; unset ones keep ImageTolerance's defaults.
ImageTolerance tolerance_from_args(Args& args);

struct DiffImageOptions {
    std::optional<std::string> path;  // --diff FILE.png
    int amplify = 8;                  // --amplify N
};
DiffImageOptions diff_options_from_args(Args& args);

// Help text for the options above.
std::string image_check_options_help();

// "voltex compare: FAIL a.png vs b.png: <summary>".
std::string verdict_line(const std::string& command, const std::string& expected, const std::string& actual,
                         const ImageVerdict& v);

// Every metric and the tolerances as lines of text ("PSNR 71.2 dB, RMSE 0.02, SSIM 1.0000"),
// for a JUnit failure's body or a log.
std::string verdict_details(const ImageVerdict& v);

// Every metric, the tolerances and the verdict. PSNR is null for identical images (JSON has
// no infinity); sizes are always given, metrics only when the sizes match.
nlohmann::json verdict_json(const std::string& expected, const std::string& actual, const ImageVerdict& v);

// The exit status of a check: 0 pass, 1 fail.
inline int verdict_status(const ImageVerdict& v) { return v.pass ? 0 : 1; }

}  // namespace voltex
