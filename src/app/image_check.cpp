#include "app/image_check.h"

#include <cmath>
#include <cstdio>

namespace voltex {

ImageTolerance tolerance_from_args(Args& args) {
    ImageTolerance t;
    if (auto d = args.number("--max-diff")) t.max_diff = *d;
    if (auto f = args.number("--max-fraction")) t.max_fraction = *f;
    if (auto p = args.number("--psnr")) t.min_psnr = *p;
    check_tolerance(t, "--", '-');
    return t;
}

DiffImageOptions diff_options_from_args(Args& args) {
    DiffImageOptions o;
    o.path = args.value("--diff");
    if (auto a = args.count("--amplify", 1, 255)) o.amplify = int(*a);
    return o;
}

std::string image_check_options_help() {
    return R"(Image check options (compare, render --golden, regress cases):
  --max-diff N            a pixel is over when any of R, G, B differs by more than N (0..255;
                          default 0)
  --max-fraction F        fraction of pixels allowed over max-diff (0..1; default 0)
  --psnr DB               also fail below this PSNR (default: none, PSNR is only reported)
                          The defaults demand identical R, G, B (alpha is ignored): on one
                          Mesa version voltex renders are byte-identical, so any difference
                          is a change. Tolerances are for other drivers and Mesa versions.
  --diff FILE.png         diff image: expected dimmed, difference x amplify in grey, pixels
                          over max-diff in magenta (written whenever the sizes match)
  --amplify N             difference gain in the diff image (default 8)
  Exit status: 0 pass, 1 fail (differences over the tolerances, or sizes differ), 2 a file
  that cannot be read or a bad option.
)";
}

std::string verdict_line(const std::string& command, const std::string& expected, const std::string& actual,
                         const ImageVerdict& v) {
    return "voltex " + command + ": " + verdict_word(v) + " " + expected + " vs " + actual + ": " + v.summary;
}

std::string verdict_details(const ImageVerdict& v) {
    auto num = [](double x, const char* format = "%.4g") {
        char buf[64];
        std::snprintf(buf, sizeof(buf), format, x);
        return std::string(buf);
    };
    const ImageTolerance& t = v.tolerance;
    std::string s = "expected " + std::to_string(v.expected_width) + "x" + std::to_string(v.expected_height) +
                    ", actual " + std::to_string(v.actual_width) + "x" + std::to_string(v.actual_height) + "\n";
    if (v.same_size) {
        const ImageDiff& d = v.diff;
        s += "PSNR " + psnr_text(d.psnr) + ", RMSE " + num(d.rmse) + ", SSIM " + num(d.ssim, "%.4f") + "\n";
        s += "max |difference| " + num(d.max_abs) + " (R " + num(d.max_abs_channel[0]) + ", G " +
             num(d.max_abs_channel[1]) + ", B " + num(d.max_abs_channel[2]) + ")\n";
        s += "mean signed difference, actual - expected: R " + num(d.mean_signed[0]) + ", G " +
             num(d.mean_signed[1]) + ", B " + num(d.mean_signed[2]) + "\n";
        s += "pixels over max-diff: " + std::to_string(d.pixels_over_tolerance) + " of " + std::to_string(d.pixels()) +
             " (fraction " + num(d.fraction_over_tolerance()) + ")\n";
    }
    s += "tolerance: max-diff " + num(t.max_diff) + ", max-fraction " + num(t.max_fraction) + ", psnr " +
         (t.min_psnr ? ">= " + num(*t.min_psnr) + " dB" : std::string("not judged")) + "\n";
    return s;
}

nlohmann::json verdict_json(const std::string& expected, const std::string& actual, const ImageVerdict& v) {
    using nlohmann::json;
    auto rgb = [](const std::array<double, 3>& c) { return json{{"r", c[0]}, {"g", c[1]}, {"b", c[2]}}; };
    const ImageTolerance& t = v.tolerance;
    json j;
    j["verdict"] = v.pass ? "pass" : "fail";
    j["summary"] = v.summary;
    j["expected"] = expected;
    j["actual"] = actual;
    j["expected_size"] = {v.expected_width, v.expected_height};
    j["actual_size"] = {v.actual_width, v.actual_height};
    j["same_size"] = v.same_size;
    j["tolerance"] = {{"max_diff", t.max_diff},
                      {"max_fraction", t.max_fraction},
                      {"psnr", t.min_psnr ? json(*t.min_psnr) : json(nullptr)}};
    if (!v.same_size) return j;
    const ImageDiff& d = v.diff;
    j["width"] = d.width;
    j["height"] = d.height;
    j["identical"] = d.max_abs == 0;
    j["psnr"] = std::isinf(d.psnr) ? json(nullptr) : json(d.psnr);
    j["rmse"] = d.rmse;
    j["ssim"] = d.ssim;
    j["max_abs"] = rgb(d.max_abs_channel);
    j["max_abs"]["overall"] = d.max_abs;
    j["mean_signed_diff"] = rgb(d.mean_signed);  // actual - expected: a bias
    j["pixels"] = d.pixels();
    j["pixels_over_max_diff"] = d.pixels_over_tolerance;
    j["fraction_over_max_diff"] = d.fraction_over_tolerance();
    return j;
}

}  // namespace voltex
