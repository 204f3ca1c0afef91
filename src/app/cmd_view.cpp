// voltex view [SCENE.json] [options]: the desktop viewer (src/viewer/).
#include <iostream>

#include "app/cli_args.h"
#include "app/commands.h"
#include "app/scene_options.h"
#include "viewer/viewer_app.h"
#include "viewer/viewer_ui.h"

namespace voltex {

int cmd_view(const CommandArgs& argv) {
    Args args(argv, {"--orthographic", "--validation", "--no-ui", "--help"});
    if (args.flag("--help")) {
        std::cout << "voltex view [SCENE.json] [options] [--script FILE] [--frames N] [--stats FILE.json] [--no-ui]\n\n"
                  << viewer_bindings_text() << "\n"
                  << shared_options_help();
        return 0;
    }
    ViewerOptions o;
    o.scene = scene_from_args(args);
    o.script_path = args.value("--script").value_or("");
    o.stats_path = args.value("--stats").value_or("");
    o.frames = args.count("--frames", 1, 100000).value_or(0);
    o.validation = args.flag("--validation");
    o.show_ui = !args.flag("--no-ui");
    args.finish();
    ViewerApp app(o);
    return app.run();
}

}  // namespace voltex
