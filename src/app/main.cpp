// voltex: command-line entry point. Dispatches to the subcommands in src/app/cmd_*.cpp and
// turns every error into one line on stderr and a non-zero exit status.
#include <cstring>
#include <exception>
#include <iostream>
#include <map>
#include <new>

#include "app/commands.h"
#include "app/image_check.h"
#include "app/scene_options.h"
#include "util/error.h"

namespace {

const char* kUsage = R"(voltex — volume renderer for CT and MRI with BC3-compressed 3D textures

Usage:
  voltex render [SCENE.json] [-o out.png] [options]   headless render to PNG (no scene and no
                                                      --volume: the built-in default scene)
  voltex render [SCENE.json] --golden G.png [image check options] [--update-golden]
                                                      render and compare with G.png (exit 0/1/2
                                                      as compare); --update-golden rewrites it
  voltex compare EXPECTED.png ACTUAL.png [image check options] [--json] [--quiet]
                                                      image regression check: one-line verdict,
                                                      --json every metric
  voltex regress SUITE.json [--junit F.xml] [--diff-dir DIR] [--update] [--cache DIR]
                 [--amplify N] [--threads N] [--device N|TEXT] [--validation] [--quiet]
                                                      render a suite of scenes against golden
                                                      images; summary table, JUnit XML; exit 1
                                                      if any case fails (format: docs/ci.md)
  voltex info VOLUME [--raw-* options] [--bins N]     dims, type, spacing, range, histogram
  voltex view [SCENE.json] [options] [--script F] [--frames N] [--no-ui]
                                                      desktop viewer (voltex view --help: keys)
  voltex compress VOLUME --tf TF [--encoding bc3|rgba8] [--quality Q] -o out.ktx2
                                                      classify + encode to KTX2 (scenes load it)
  voltex memory [SCENE.json] [--volume ...] [--encoding rgba8,bc3,bc4,r8,r16] [--budget 768MiB]
                [--json] [--csv F] [--plot F.png] [--images]
                                                      device memory per image, volume, total
  voltex bench compress [--volume ... | --only LABEL] [--threads 1,2,4] [--quality fast,balanced,best] [--peers]
                        [--repeats N] [--csv F] [--plot F.png]
                                                      BC3 encoder speed and error, against peers
  voltex bench render [SCENE.json] [--frames 10] [-o F.png] [--csv F] [--plot F.png] [--skipping] [--peers]
                                                      memory fit and RGBA8-vs-BC3 frame times
  voltex bench prepare [SCENE.json ...] [--threads 1,2,4,8,16] [--repeats 3] [--host-textures] [--csv F] [--plot F.png]
                                                      scene preparation per stage against threads
  voltex tradeoff [SCENE.json] [options] [--csv F] [--plot F.png] [--images DIR]
                  [--frames 5] [--reference-step 0.05]
                                                      speed/memory/error sweep against the CPU reference

)";

}  // namespace

int main(int argc, char** argv) {
    using namespace voltex;
    const std::map<std::string, int (*)(const CommandArgs&)> commands = {
        {"render", cmd_render},
        {"info", cmd_info},
        {"memory", cmd_memory},
        {"bench", cmd_bench},
        {"tradeoff", cmd_tradeoff},
        {"compress", cmd_compress},
        {"view", cmd_view},
        {"compare", cmd_compare},
        {"regress", cmd_regress},
    };
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        std::cout << kUsage << shared_options_help() << "\n" << image_check_options_help();
        return argc < 2 ? 2 : 0;
    }
    if (!std::strcmp(argv[1], "--version")) {
        std::cout << "voltex " << VOLTEX_VERSION << "\n";
        return 0;
    }
    auto it = commands.find(argv[1]);
    if (it == commands.end()) {
        std::cerr << "voltex: unknown command '" << argv[1] << "' (see voltex --help)\n";
        return 2;
    }
    try {
        return it->second(CommandArgs(argv + 2, argv + argc));
    } catch (const Error& e) {
        std::cerr << "voltex: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "voltex: out of memory\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "voltex: internal error: " << e.what() << "\n";
        return 4;
    }
}
