// --script: a text file of viewer commands run one after another, for tests, demos and
// screenshots. One command a line, words separated by spaces, '#' starts a comment.
// A command starts when the one before it has finished (a screenshot is written, a resize
// has taken effect, ...); `wait` adds time. When the script ends the viewer stays open,
// so scripts for tests end with `quit`.
//
//   camera AZ EL [ZOOM]        set the orbit camera (degrees; zoom 1 fits the scene)
//   pan X Y Z                  shift the orbit centre (world units)
//   drag BUTTON X0 Y0 X1 Y1 [STEPS]   a mouse drag in window pixels, one step a picture;
//                              BUTTON: left (orbit), right (zoom), middle or shift-left (pan)
//   orbit PIXELS SECONDS [HZ]  a left drag across the window's middle, PIXELS to the right
//                              in SECONDS, the mouse reporting at HZ (60) whatever the
//                              frames do (drag, by contrast, moves one step a picture)
//   scroll CLICKS              mouse wheel; positive zooms in
//   key NAME                   press a key: a letter, plus, minus, esc, f1 (see the help)
//   volume N                   the volume that TF commands edit (0 = first)
//   tf NAME|FILE               load a TF preset or JSON file
//   opacity X A                set (or add) the opacity point at X (in the TF's space)
//   color X R G B              set (or add) the colour point at X
//   window LEVEL WIDTH         window/level of the TF (in the TF's space)
//   save-tf PATH               write the TF being edited as JSON
//   visible N on|off           show or hide volume N
//   crop X0:X1,Y0:Y1,Z0:Z1|off crop the volume to voxels [X0, X1) x ... (as --crop), or not
//   pane off|sagittal|coronal|axial   the section pane (as `voltex render --section`)
//   crop-face x|y|z lo|hi TO SECONDS   drag one face of the crop box to TO, a voxel at a time
//   spacing S                  slice spacing in voxels
//   framebuffer rgba8|rgba16f|rgba32f
//   encoding rgba8|bc3
//   ui on|off                  show or hide the overlay
//   help on|off                the key overlay
//   resize W H                 resize the window; waits until the swapchain has that size
//   minimise / restore         iconify the window and back
//   wait SECONDS
//   wait-encode                wait until every background encode has been uploaded
//   frames N                   render N frames and print their median frame time
//   wait-full                  wait until the full-quality picture of the latest view is shown
//   wait-rendering QUALITY     wait until a draft, refined or full picture is being rendered
//   screenshot PATH            write what the window shows at full quality (PNG, atomically)
//   print-camera               print the camera as `voltex render` options
//   print-state                print whether the view moves (coarse spacing) and what was drawn
//   quit
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace voltex {

class ViewerApp;

struct ScriptCommand {
    int line = 0;
    std::string name;
    std::vector<std::string> args;
};

struct Script {
    std::string source;  // file name, for messages
    std::vector<ScriptCommand> commands;
};

// Checks command names, argument counts and numbers up front, so that a typo fails at the
// start, not minutes in. Throws voltex::Error("SOURCE:LINE: ...").
Script parse_script(const std::string& text, const std::string& source);
Script load_script(const std::string& path);

// The names `key` takes: a letter a-z, plus, minus, esc, f1.
bool is_script_key(const std::string& name);
// Presses it as the keyboard would: a typed character, or a GLFW key for esc and f1.
void press_script_key(ViewerApp& app, const std::string& name);

class ScriptRunner {
public:
    explicit ScriptRunner(Script script);

    // Runs commands until one has to wait (time, frames, an encode, the window) or the
    // script ends. Call once per main-loop turn. Throws voltex::Error on a failed command.
    void step(ViewerApp& app, double now_seconds);
    bool finished() const { return next_ >= script_.commands.size() && !until_; }

private:
    void start(const ScriptCommand& c, ViewerApp& app, double now);
    [[noreturn]] void fail(const ScriptCommand& c, const std::string& what) const;

    Script script_;
    std::size_t next_ = 0;
    // The running command is done when this returns true; called once per step.
    std::function<bool(ViewerApp&, double now)> until_;
    const ScriptCommand* running_ = nullptr;
    double deadline_ = 0;  // the running command fails if not done by then
    std::size_t volume_ = 0;
};

}  // namespace voltex
