// voltex bench compress|render|prepare [options]
#include "app/commands.h"
#include "util/error.h"

namespace voltex {

int bench_compress(const CommandArgs& args);
int bench_render(const CommandArgs& args);
int bench_prepare(const CommandArgs& args);

int cmd_bench(const CommandArgs& args) {
    if (args.empty()) throw Error("bench: say which: 'bench compress', 'bench render' or 'bench prepare'");
    CommandArgs rest(args.begin() + 1, args.end());
    if (args[0] == "compress") return bench_compress(rest);
    if (args[0] == "render") return bench_render(rest);
    if (args[0] == "prepare") return bench_prepare(rest);
    throw Error("bench: unknown benchmark '" + args[0] + "' (compress, render, prepare)");
}

}  // namespace voltex
