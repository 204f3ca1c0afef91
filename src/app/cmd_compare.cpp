// voltex compare EXPECTED.png ACTUAL.png [tolerances] [--diff F.png] [--json]: the image
// check of a regression test, for images made by anything.
//
// Exit status as diff(1) has it, so a CI script can tell a changed picture (1) from a broken
// step (2): every voltex::Error here, a bad option included, is 2 rather than main's 1.
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/image_check.h"
#include "util/error.h"
#include "util/image_compare.h"
#include "util/png_io.h"

namespace voltex {
namespace {

int compare(const CommandArgs& argv, bool& json) {
    Args args(argv, {"--json", "--quiet"});
    json = args.flag("--json");
    const bool quiet = args.flag("--quiet");
    const ImageTolerance tolerance = tolerance_from_args(args);
    const DiffImageOptions diff = diff_options_from_args(args);
    args.finish();
    const auto files = args.positionals();
    if (files.size() != 2)
        throw Error("compare: needs two PNG files, EXPECTED and ACTUAL (got " + std::to_string(files.size()) + ")");

    const Rgba8Image expected = read_png_rgba8(files[0]);
    const Rgba8Image actual = read_png_rgba8(files[1]);
    const ImageVerdict v = judge_images(expected, actual, tolerance);
    if (diff.path && v.same_size)
        write_png_rgba8(*diff.path, marked_diff_image(expected, actual, tolerance.max_diff, diff.amplify));

    if (json) {
        nlohmann::json j = verdict_json(files[0], files[1], v);
        j["diff_image"] = diff.path && v.same_size ? nlohmann::json(*diff.path) : nlohmann::json(nullptr);
        std::cout << j.dump(2) << "\n";
    } else if (!quiet || !v.pass) {
        std::cout << verdict_line("compare", files[0], files[1], v) << "\n";
    }
    return verdict_status(v);
}

}  // namespace

int cmd_compare(const CommandArgs& argv) {
    bool json = false;
    try {
        return compare(argv, json);
    } catch (const Error& e) {
        std::cerr << "voltex: " << e.what() << "\n";
        if (json) std::cout << nlohmann::json{{"verdict", "error"}, {"error", e.what()}}.dump(2) << "\n";
        return 2;
    }
}

}  // namespace voltex
