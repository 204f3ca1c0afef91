// Regression suites: the suite file format, and `voltex regress` on the repository's own
// golden suite — passing as it is, failing with an altered golden image,
// and writing a report a JUnit parser (Python's xml.etree) reads.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/regress_suite.h"
#include "test_support.h"
#include "util/image_compare.h"
#include "util/png_io.h"

using namespace voltex;
using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

CommandRun run_cli(const std::string& args) { return run_command(std::string(VOLTEX_CLI) + " " + args); }

std::string suite_path() { return source_dir() + "/tests/golden/suite.json"; }

}  // namespace

// ---- the suite file ---------------------------------------------------------------------------

TEST(RegressSuite, DefaultsPathsAndOptions) {
    Suite s = parse_suite(R"({"name": "mine", "defaults": {"max_diff": 3, "psnr": 40},
        "cases": [
          {"name": "a", "scene": "scenes/a.json", "golden": "golden/a.png"},
          {"name": "b", "scene": "/abs/b.json", "golden": "b.png", "tolerance": {"max_fraction": 0.01, "psnr": null},
           "options": {"width": 256, "spacing": 0.25, "encoding": "rgba8", "orthographic": true,
                       "background": [0, 0.5, 1], "tf": "grayscale"}}]})",
                          "/data/suites/s.json");
    EXPECT_EQ(s.name, "mine");
    ASSERT_EQ(s.cases.size(), 2u);
    EXPECT_EQ(s.cases[0].scene, "/data/suites/scenes/a.json");
    EXPECT_EQ(s.cases[0].golden, "/data/suites/golden/a.png");
    EXPECT_EQ(s.cases[0].tolerance.max_diff, 3);
    EXPECT_EQ(s.cases[0].tolerance.min_psnr, 40);
    EXPECT_EQ(s.cases[1].scene, "/abs/b.json");
    EXPECT_EQ(s.cases[1].tolerance.max_diff, 3);  // from the defaults
    EXPECT_EQ(s.cases[1].tolerance.max_fraction, 0.01);
    EXPECT_FALSE(s.cases[1].tolerance.min_psnr);  // null drops the default
    const std::vector<std::string> options{"--background", "0,0.5,1", "--encoding", "rgba8", "--orthographic",
                                           "--spacing",    "0.25",    "--tf",       "grayscale", "--width", "256"};
    EXPECT_EQ(s.cases[1].options, options);  // nlohmann's objects are sorted by key
    EXPECT_EQ(parse_suite(R"({"cases": [{"name": "a", "scene": "a.json", "golden": "a.png"}]})", "x/golden.json").name,
              "golden");
}

TEST(RegressSuite, MistakesNameTheField) {
    auto bad = [](const std::string& json, std::vector<std::string> parts) {
        parts.insert(parts.begin(), "s.json");
        expect_error([&] { parse_suite(json, "s.json"); }, parts);
    };
    const std::string ok_case = R"("name": "a", "scene": "a.json", "golden": "a.png")";
    bad(R"({"cases": [{)" + ok_case + R"(, "tolerence": {}}]})", {"cases[0].tolerence", "unknown field"});
    bad(R"({"cases": [{)" + ok_case + R"(, "tolerance": {"max_dif": 1}}]})", {"cases[0].tolerance.max_dif", "unknown"});
    bad(R"({"cases": [{)" + ok_case + R"(, "options": {"widht": 1}}]})", {"cases[0].options.widht", "unknown"});
    bad(R"({"cases": [{)" + ok_case + R"(, "options": {"width": "big"}}]})", {"cases[0].options.width", "number"});
    bad(R"({"cases": [{)" + ok_case + R"(, "tolerance": {"max_diff": 300}}]})", {"cases[0].tolerance.max_diff", "255"});
    bad(R"({"defaults": {"max_fraction": 2}, "cases": [{)" + ok_case + "}]}", {"defaults.max_fraction"});
    bad(R"({"cases": [{"name": "a", "scene": "a.json"}]})", {"cases[0].golden", "missing"});
    bad(R"({"cases": [{)" + ok_case + "}, {" + ok_case + "}]}", {"cases[1].name", "twice"});
    bad(R"({"cases": []})", {"cases", "non-empty"});
    bad(R"({"cases": [{)" + ok_case + "}], \"extra\": 1}", {"extra", "unknown field"});
    bad("{", {"not valid JSON"});
}

// The golden test and the suite judge with the same numbers: the suite file holds them.
TEST(RegressSuite, RepositorySuiteHasTheDefaultScene) {
    Suite s = load_suite(suite_path());
    const SuiteCase& c = find_case(s, "default_scene");
    EXPECT_TRUE(fs::exists(c.scene)) << c.scene;
    EXPECT_TRUE(fs::exists(c.golden)) << c.golden;
    EXPECT_EQ(c.tolerance.max_diff, 12);
    EXPECT_EQ(c.tolerance.min_psnr, 45);
}

// ---- voltex regress ----------------------------------------------------------------------------

// What CI runs: the repository's golden suite, with a JUnit report.
TEST(RegressCli, RepositorySuitePassesAndTheReportParses) {
    const std::string junit = output_dir() + "/junit.xml";
    fs::remove(junit);
    CommandRun r = run_cli("regress " + suite_path() + " --junit " + junit + " --validation");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("voltex regress: PASS default_scene: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 case(s), 1 passed, 0 failed, 0 error(s)"), std::string::npos) << r.out;
    VOLTEX_REQUIRE(have_python(), kPython);
    CommandRun x = read_junit_with_python(junit);
    EXPECT_EQ(x.status, 0) << x.out;
    EXPECT_EQ(x.out, "tests=1 failures=0 errors=0 cases=1\n");
}

// The suite copied beside an altered golden image must fail, say so in the report, and
// leave a diff image; a case whose scene is missing is an error, and the run goes on. The
// folder is kept (build/test-output/<this test>/): docs/ci-sample/ was made from it.
TEST(RegressCli, AlteredGoldenFailsAndTheReportSaysSo) {
    const fs::path dir = output_dir();
    fs::remove_all(dir);
    fs::create_directories(dir);
    nlohmann::json suite = nlohmann::json::parse(std::ifstream(suite_path()));
    ASSERT_EQ(suite["cases"].size(), 1u);
    auto& c = suite["cases"][0];
    c["scene"] = (fs::path(suite_path()).parent_path() / c["scene"].get<std::string>()).lexically_normal().string();
    const std::string golden_name = c["golden"];
    Rgba8Image golden = read_png_rgba8(source_dir() + "/tests/golden/" + golden_name);
    // A soft bump of +40 (what a changed transfer function or blend might do locally): over
    // max-diff 12 in its core, below it on its rim, where the diff image shows grey. And one
    // pixel changed by 50 on its own, which the diff image must still show.
    auto at = [&](uint32_t x, uint32_t y) { return &golden.rgba[(std::size_t(y) * golden.width + x) * 4]; };
    for (uint32_t y = 200; y < 300; ++y)
        for (uint32_t x = 200; x < 300; ++x) {
            const double d2 = (double(x) - 250) * (double(x) - 250) + (double(y) - 250) * (double(y) - 250);
            const int add = int(std::lround(40 * std::exp(-d2 / 200)));
            for (int ch = 0; ch < 3; ++ch) at(x, y)[ch] = uint8_t(std::min(at(x, y)[ch] + add, 255));
        }
    uint8_t* single = at(400, 120);
    single[1] = uint8_t(single[1] < 128 ? single[1] + 50 : single[1] - 50);
    write_png_rgba8((dir / golden_name).string(), golden);
    suite["cases"].push_back({{"name", "missing <scene> & \"more\""}, {"scene", "nowhere.json"},
                              {"golden", golden_name}});
    std::ofstream((dir / "suite.json").string()) << suite.dump(2);

    const std::string junit = (dir / "junit.xml").string(), diffs = (dir / "diffs").string();
    CommandRun r = run_cli("regress " + (dir / "suite.json").string() + " --junit " + junit + " --diff-dir " + diffs);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("voltex regress: FAIL default_scene: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("over max-diff 12, max 50, PSNR "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("ERROR missing <scene>"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("2 case(s), 0 passed, 1 failed, 1 error(s)"), std::string::npos) << r.out;
    Rgba8Image diff = read_png_rgba8(diffs + "/default_scene.diff.png");
    auto marked = [&](uint32_t x, uint32_t y) {
        const uint8_t* p = &diff.rgba[(std::size_t(y) * diff.width + x) * 4];
        return p[0] == kDiffMarker[0] && p[1] == kDiffMarker[1] && p[2] == kDiffMarker[2];
    };
    EXPECT_TRUE(marked(400, 120));
    EXPECT_TRUE(marked(250, 250));
    // The rim, +4: within the tolerance, so grey (4 x 8) over the dimmed (altered) golden.
    const std::size_t rim = (std::size_t(272) * diff.width + 250) * 4;
    EXPECT_EQ(int(diff.rgba[rim + 1]), golden.rgba[rim + 1] / 4 + 32);
    EXPECT_FALSE(marked(10, 10));
    EXPECT_TRUE(fs::exists(diffs + "/default_scene.actual.png"));

    VOLTEX_REQUIRE(have_python(), kPython);
    CommandRun x = read_junit_with_python(junit);
    EXPECT_EQ(x.status, 0) << x.out;
    EXPECT_EQ(x.out.rfind("tests=2 failures=1 errors=1 cases=2\nfailure: default_scene | ", 0), 0u) << x.out;
    EXPECT_NE(x.out.find("over max-diff 12, max 50"), std::string::npos) << x.out;
    EXPECT_NE(x.out.find("error: missing <scene> & \"more\" | " + (dir / "nowhere.json").string()), std::string::npos)
        << x.out;
}

// --update makes the golden images (in a folder that does not exist yet), with the case's
// options applied; the next run passes them byte for byte.
TEST(RegressCli, UpdateWritesGoldensThatThenPass) {
    TempDir dir;
    const std::string scene = source_dir() + "/assets/scenes/default.json";
    std::ofstream(dir.file("suite.json")) << R"({"cases": [{"name": "small", "scene": ")" << scene
                                           << R"(", "golden": "new/small.png",
        "options": {"width": 40, "height": 24, "encoding": "rgba8", "azimuth": 10}}]})";
    CommandRun r = run_cli("regress " + dir.file("suite.json") + " --update --quiet");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("1 case(s), 0 passed, 1 updated, 0 failed, 0 error(s)"), std::string::npos) << r.out;
    Rgba8Image golden = read_png_rgba8(dir.file("new/small.png"));
    EXPECT_EQ(golden.width, 40u);
    EXPECT_EQ(golden.height, 24u);
    r = run_cli("regress " + dir.file("suite.json"));
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("voltex regress: PASS small: identical (40x24)"), std::string::npos) << r.out;
}

TEST(RegressCli, UnreadableSuiteExitsTwo) {
    CommandRun r = run_cli("regress " + output_dir() + "/no-suite.json");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("no-suite.json"), std::string::npos) << r.out;
}
