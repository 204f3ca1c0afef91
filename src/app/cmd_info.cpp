// voltex info VOLUME [--raw-* options] [--bins N]: what a volume file holds.
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "volume/read_volume.h"
#include "volume/volume_info.h"

namespace voltex {

int cmd_info(const CommandArgs& argv) {
    Args args(argv, {});
    auto pos = args.positionals();
    if (pos.size() != 1) throw Error("info: give exactly one VOLUME file");
    ReadOptions options;
    options.raw = raw_options_from_args(args);
    options.series = args.value("--series").value_or("");
    auto bins = args.count("--bins", 2, 256).value_or(16);
    args.finish();
    Volume vol = read_volume(pos[0], options);
    std::cout << describe_volume(vol, int(bins));
    return 0;
}

}  // namespace voltex
