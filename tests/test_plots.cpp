// The --plot paths: scripts/plot.py draws each kind from a CSV, the commands hand it their
// CSV, and every failure is one line that leaves no PNG and no temporary file behind.
#include <cstdlib>
#include <optional>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_support.h"
#include "util/plot_script.h"
#include "util/png_io.h"

using namespace voltex;
using namespace voltex::test;
namespace fs = std::filesystem;

namespace {

std::string write_text(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::set<std::string> names_in(const std::string& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
    return out;
}

// A fresh, empty folder for one test's files.
std::string empty_dir() {
    std::string dir = output_dir();
    for (const auto& e : fs::directory_iterator(dir)) fs::remove_all(e.path());
    return dir;
}

// The PNG has the expected size and is a drawing: many colours, white margins, and ink (a
// title) near the top. A blank or single-colour image fails each of these.
void expect_plot(const std::string& png, uint32_t width, uint32_t height) {
    ASSERT_TRUE(fs::exists(png)) << png;
    Rgba8Image img = read_png_rgba8(png);
    EXPECT_EQ(img.width, width) << png;
    EXPECT_EQ(img.height, height) << png;
    std::set<uint32_t> colours;
    std::size_t white = 0, dark_top = 0;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const uint8_t* p = &img.rgba[(std::size_t(y) * img.width + x) * 4];
            colours.insert(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
            white += p[0] == 255 && p[1] == 255 && p[2] == 255;
            dark_top += y < 30 && p[0] < 80 && p[1] < 80 && p[2] < 80;
        }
    std::size_t pixels = std::size_t(img.width) * img.height;
    EXPECT_GT(colours.size(), 50u) << png << ": too few colours for a chart";
    EXPECT_GT(white, pixels / 2) << png << ": expected a white background";
    EXPECT_LT(white, pixels - pixels / 50) << png << ": almost nothing drawn";
    EXPECT_GT(dark_top, 100u) << png << ": no title";
}

const std::string kMemoryCsv =
    "encoding,volume,brick,dims,bytes\n"
    "rgba8,0,0,128x128x113,7405568\nrgba8,0,all,,7405568\nrgba8,1,all,,3000000\n"
    "rgba8,all,target,,2097152\nrgba8,all,total,,12502720\n"
    "bc3,0,0,128x128x116,1900544\nbc3,0,all,,1900544\nbc3,1,all,,750000\n"
    "bc3,all,target,,2097152\nbc3,all,total,,4747696\n"
    "r8,0,all,,1851392\nr8,1,all,,750000\nr8,all,target,,2097152\nr8,all,total,,4698544\n";

const std::string kCompressCsv =
    "# CPU: test machine\n"
    "volume,encoder,threads,seconds_median,mvoxels_per_s,speedup,psnr_rgb,psnr_alpha,psnr_rgba,"
    "psnr_rgba_nonconst,max_error,fast_path_share\n"
    "a.nii.gz,fast,1,0.034,1014,1,44.2,53.9,45.3,41.3,20,0.6\n"
    "a.nii.gz,fast,2,0.018,1941,1.9,44.2,53.9,45.3,41.3,20,0.6\n"
    "a.nii.gz,best,1,0.70,49,1,45.1,54.0,46.1,42.4,18,0.6\n"
    "a.nii.gz,best,2,0.36,96,1.9,45.1,54.0,46.1,42.4,18,0.6\n"
    "b.nii.gz,fast,1,0.004,1800,1,43.2,50.1,44.0,40.7,22,0.5\n"
    "b.nii.gz,fast,2,0.002,3500,1.9,43.2,50.1,44.0,40.7,22,0.5\n"
    "b.nii.gz,stb-normal,1,0.03,150,1,44.0,51.0,45.0,41.5,21,0\n";

const std::string kRenderCsv =
    "# CPU: test machine; device test GPU\n"
    "encoding,frame,azimuth,frame_ms,geometry_ms,draw_ms,slices\n"
    "rgba8,1,20,57.1,1.0,56.1,165\nbc3,1,20,83.6,0.9,82.7,165\n"
    "rgba8,2,56,52.4,1.0,51.4,176\nbc3,2,56,76.6,0.9,75.7,176\n"
    "rgba8,3,92,47.1,1.0,46.1,170\nbc3,3,92,72.9,0.9,72.0,170\n";

const char* kPrepareCsv =
    "# test machine\nscene,threads,repeat,read_ms,classify_ms,encode_ms,total_ms\n"
    "mri,1,0,400,300,150,900\nmri,1,1,410,310,160,920\nmri,2,0,400,160,80,680\nmri,2,1,390,150,80,660\n"
    "four,1,0,2000,3000,900,6200\nfour,2,0,2000,1600,470,4200\n";

// Without the psnr column (renamed), the tradeoff plots cannot be drawn.
std::string tradeoff_csv(bool with_psnr) {
    return std::string("dataset,axis,encoding,quality,spacing,framebuffer,encode_ms,frame_ms,slices,device_bytes,") +
           "rmse," + (with_psnr ? "psnr" : "psnr_db") + ",max_abs,ssim,pareto_time,pareto_memory\n" +
           "ct,spacing,rgba8,balanced,2,rgba16f,10,45,100,30000000,3.1,45.1,20,0.95,1,0\n"
           "ct,spacing,rgba8,balanced,1,rgba16f,10,85,200,30000000,2.5,47.0,18,0.96,1,1\n"
           "ct,spacing,rgba8,balanced,0.5,rgba16f,10,160,400,30000000,3.5,44.3,22,0.94,0,0\n"
           "ct,spacing,bc3,balanced,2,rgba16f,20,78,100,7000000,9.8,28.3,60,0.80,0,1\n"
           "ct,spacing,bc3,balanced,1,rgba16f,20,155,200,7000000,9.9,28.2,60,0.80,0,0\n"
           "ct,spacing,bc3,balanced,0.5,rgba16f,20,310,400,7000000,10.2,27.9,61,0.79,0,0\n"
           "ct,quality,bc3,best,0.5,rgba16f,50,312,400,7000000,9.7,28.4,58,0.81,0,1\n";
}

// Sets an environment variable for one scope (tests run one per process under ctest).
struct ScopedEnv {
    std::string name;
    std::optional<std::string> old;
    ScopedEnv(const std::string& n, const std::string& value) : name(n) {
        if (const char* o = std::getenv(n.c_str())) old = o;
        setenv(n.c_str(), value.c_str(), 1);
    }
    ~ScopedEnv() {
        if (old) setenv(name.c_str(), old->c_str(), 1);
        else unsetenv(name.c_str());
    }
};

CommandRun run_cli(const std::string& args) { return run_command(std::string(VOLTEX_CLI) + " " + args); }

}  // namespace

TEST(PlotScript, DrawsEveryKindFromACsv) {
    std::string dir = empty_dir();
    std::string memory = write_text(dir + "/memory.csv", kMemoryCsv);
    std::string compress = write_text(dir + "/compress.csv", kCompressCsv);
    std::string render = write_text(dir + "/render.csv", kRenderCsv);
    std::string tradeoff = write_text(dir + "/tradeoff.csv", tradeoff_csv(true));
    std::string prepare = write_text(dir + "/prepare.csv", kPrepareCsv);
    run_plot_script("prepare", prepare, dir + "/prepare.png", {});
    run_plot_script("memory", memory, dir + "/memory.png",
                    {"--machine", "test machine", "--budget", "10000000", "--baseline", "r8", "--volume-name=a.nii"});
    run_plot_script("compress-time", compress, dir + "/compress.png", {});
    run_plot_script("compress-psnr", compress, dir + "/compress-psnr.png", {});
    run_plot_script("render", render, dir + "/render.png", {"--machine", "test machine"});
    run_plot_script("tradeoff-time", tradeoff, dir + "/tradeoff.png", {});
    run_plot_script("tradeoff-memory", tradeoff, dir + "/tradeoff-memory.png", {});
    expect_plot(dir + "/memory.png", 1000, 650);
    expect_plot(dir + "/compress.png", 1000, 650);
    expect_plot(dir + "/compress-psnr.png", 1000, 650);
    expect_plot(dir + "/render.png", 1200, 600);
    expect_plot(dir + "/tradeoff.png", 950, 700);  // one dataset: one panel
    expect_plot(dir + "/tradeoff-memory.png", 950, 700);
    expect_plot(dir + "/prepare.png", 1000, 650);
    EXPECT_EQ(names_in(dir).size(), 12u) << "temporary files left behind";
}

TEST(PlotScript, MissingColumnIsOneLineAndLeavesThePreviousPng) {
    std::string dir = empty_dir();
    std::string csv = write_text(dir + "/no_psnr.csv", tradeoff_csv(false));
    std::string png = write_text(dir + "/tradeoff.png", "previous content");
    expect_error([&] { run_plot_script("tradeoff-time", csv, png, {}); }, {png + ": ", "no column psnr"});
    EXPECT_EQ(read_text(png), "previous content");
    EXPECT_EQ(names_in(dir), (std::set<std::string>{"no_psnr.csv", "tradeoff.png"}));
}

TEST(PlotScript, ScriptNotFoundNamesTheFolderVariable) {
    std::string dir = empty_dir();
    ScopedEnv env("VOLTEX_SCRIPTS", dir + "/nowhere");
    std::string csv = write_text(dir + "/render.csv", kRenderCsv);
    expect_error([&] { run_plot_script("render", csv, dir + "/r.png", {}); },
                 {dir + "/r.png: ", "plot.py not found", "VOLTEX_SCRIPTS"});
    EXPECT_FALSE(fs::exists(dir + "/r.png"));
}

TEST(PlotScript, CrashingScriptGivesItsLastLine) {
    // A stand-in plot.py that fails the way Python does: a traceback over several lines.
    std::string dir = empty_dir();
    fs::create_directory(dir + "/scripts");
    write_text(dir + "/scripts/plot.py", "import sys\nprint('working...')\nraise ValueError('boom in ' + sys.argv[1])\n");
    ScopedEnv env("VOLTEX_SCRIPTS", dir + "/scripts");
    expect_error([&] { run_plot_script("render", dir + "/x.csv", dir + "/r.png", {}); },
                 {dir + "/r.png: ", "ValueError: boom in render"});
}

TEST(PlotCommands, MemoryPlotLeavesOnlyThePng) {
    // No --csv: the CSV goes to a temporary file beside the PNG and is removed again.
    std::string dir = empty_dir();
    CommandRun r = run_cli("memory --budget 16MiB --plot " + dir + "/memory.png");
    ASSERT_EQ(r.status, 0) << r.out;
    expect_plot(dir + "/memory.png", 1000, 650);
    EXPECT_EQ(names_in(dir), std::set<std::string>{"memory.png"});
}

TEST(PlotCommands, BenchCompressDrawsBothPlotsFromItsCsv) {
    std::string dir = empty_dir();
    CommandRun r = run_cli("bench compress " + source_dir() + "/assets/scenes/default.json --threads 1,2 "
                           "--quality fast --repeats 1 --csv " + dir + "/c.csv --plot " + dir + "/c.png");
    ASSERT_EQ(r.status, 0) << r.out;
    expect_plot(dir + "/c.png", 1000, 650);
    expect_plot(dir + "/c-psnr.png", 1000, 650);
    EXPECT_EQ(names_in(dir), (std::set<std::string>{"c.csv", "c.png", "c-psnr.png"}));
}

TEST(PlotCommands, BenchRenderPlot) {
    std::string dir = empty_dir();
    CommandRun r = run_cli("bench render " + source_dir() + "/assets/scenes/default.json --width 48 --height 48 "
                           "--frames 2 -o " + dir + "/frame.png --plot " + dir + "/frames.png");
    ASSERT_EQ(r.status, 0) << r.out;
    expect_plot(dir + "/frames.png", 1200, 600);
}

TEST(PlotCommands, TradeoffPlots) {
    std::string dir = empty_dir();
    CommandRun r = run_cli("tradeoff " + source_dir() + "/assets/scenes/default.json --width 32 --height 32 "
                           "--frames 1 --reference-step 0.5 --plot " + dir + "/t.png");
    ASSERT_EQ(r.status, 0) << r.out;
    expect_plot(dir + "/t.png", 950, 700);
    expect_plot(dir + "/t-memory.png", 950, 700);
}

TEST(PlotCommands, FailedPlotIsOneLineAndLeavesNothing) {
    std::string dir = empty_dir();
    CommandRun r = run_command("VOLTEX_SCRIPTS=" + dir + "/nowhere " + std::string(VOLTEX_CLI) +
                               " memory --plot " + dir + "/memory.png");
    EXPECT_EQ(r.status, 1) << r.out;
    // The report goes to stdout first; the error is the one line after it.
    std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
    EXPECT_EQ(last.rfind("voltex: " + dir + "/memory.png: ", 0), 0u) << r.out;
    EXPECT_NE(last.find("VOLTEX_SCRIPTS"), std::string::npos) << r.out;
    EXPECT_TRUE(names_in(dir).empty()) << "left behind: " << *names_in(dir).begin();
}
