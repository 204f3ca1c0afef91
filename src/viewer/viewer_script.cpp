#include "viewer/viewer_script.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>

#include <GLFW/glfw3.h>

#include "util/atomic_file.h"
#include "util/error.h"
#include "viewer/tf_edit.h"
#include "viewer/viewer_app.h"

namespace voltex {
namespace {

// Argument kinds, one letter each: n number, i whole number >= 0, w word; after '|' optional.
struct CommandSpec {
    const char* name;
    const char* args;
};
constexpr CommandSpec kCommands[] = {
    {"camera", "nn|n"},   {"pan", "nnn"},        {"drag", "wnnnn|i"},  {"scroll", "n"},
    {"key", "w"},         {"volume", "i"},       {"tf", "w"},          {"opacity", "nn"},
    {"color", "nnnn"},    {"window", "nn"},      {"save-tf", "w"},     {"visible", "iw"},
    {"spacing", "n"},     {"framebuffer", "w"},  {"encoding", "w"},    {"ui", "w"},
    {"help", "w"},        {"resize", "ii"},      {"minimise", ""},     {"restore", ""},
    {"wait", "n"},        {"wait-encode", ""},   {"frames", "i"},      {"screenshot", "w"},
    {"print-camera", ""}, {"print-state", ""},   {"quit", ""},         {"orbit", "nn|n"},
    {"wait-full", ""},    {"wait-rendering", "w"}, {"crop", "w"},       {"crop-face", "wwin"},
    {"pane", "w"},
};

constexpr double kWindowTimeout = 10, kFrameTimeout = 120, kEncodeTimeout = 1800;

bool parse_number(const std::string& s, double& out) {
    std::size_t pos = 0;
    try {
        out = std::stod(s, &pos);
    } catch (...) {
        return false;
    }
    return pos == s.size() && std::isfinite(out);
}

double number(const std::string& s) {
    double v = 0;
    parse_number(s, v);  // checked by parse_script
    return v;
}

bool on_off(const std::string& s) { return s == "on"; }

struct DragButton {
    int button;
    int mods;
};
bool drag_button(const std::string& name, DragButton& out) {
    if (name == "left") out = {GLFW_MOUSE_BUTTON_LEFT, 0};
    else if (name == "right") out = {GLFW_MOUSE_BUTTON_RIGHT, 0};
    else if (name == "middle") out = {GLFW_MOUSE_BUTTON_MIDDLE, 0};
    else if (name == "shift-left") out = {GLFW_MOUSE_BUTTON_LEFT, GLFW_MOD_SHIFT};
    else return false;
    return true;
}

// Checks of word arguments that can be made before anything runs; empty if fine.
std::string check_words(const ScriptCommand& c) {
    const std::string& a = c.args.empty() ? std::string() : c.args[0];
    DragButton b;
    if (c.name == "drag" && !drag_button(a, b)) return "button must be left, right, middle or shift-left";
    if (c.name == "wait-rendering" && a != "draft" && a != "refined" && a != "full")
        return "the quality must be draft, refined or full";
    if (c.name == "pane" && a != "off" && a != "sagittal" && a != "coronal" && a != "axial")
        return "the pane must be off, sagittal, coronal or axial";
    if (c.name == "crop-face" && (a.size() != 1 || a[0] < 'x' || a[0] > 'z') && a != "lo" && a != "hi")
        return "the axis must be x, y or z and the side lo or hi";
    if (c.name == "key" && !is_script_key(a)) return "unknown key '" + a + "'";
    if ((c.name == "ui" || c.name == "help") && a != "on" && a != "off") return "must be on or off";
    if (c.name == "visible" && c.args[1] != "on" && c.args[1] != "off") return "must be on or off";
    if (c.name == "framebuffer" && !parse_framebuffer(a)) return "must be rgba8, rgba16f or rgba32f";
    if (c.name == "encoding" && !parse_encoding(a)) return "must be one of " + encoding_names();
    if (c.name == "resize" && (number(c.args[0]) < 1 || number(c.args[1]) < 1)) return "sizes must be at least 1";
    if (c.name == "spacing" && !(number(a) > 0)) return "must be positive";
    return {};
}

}  // namespace

bool is_script_key(const std::string& name) {
    return (name.size() == 1 && name[0] >= 'a' && name[0] <= 'z') || name == "plus" || name == "minus" ||
           name == "esc" || name == "f1";
}

void press_script_key(ViewerApp& app, const std::string& name) {
    if (name == "esc") return app.key(GLFW_KEY_ESCAPE);
    if (name == "f1") return app.key(GLFW_KEY_F1);
    if (name == "plus") return app.typed('+');
    if (name == "minus") return app.typed('-');
    app.typed(unsigned(name[0]));
}

Script parse_script(const std::string& text, const std::string& source) {
    Script script;
    script.source = source;
    std::istringstream in(text);
    std::string line;
    for (int number_of_line = 1; std::getline(in, line); ++number_of_line) {
        if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
        std::istringstream words(line);
        ScriptCommand c;
        c.line = number_of_line;
        if (!(words >> c.name)) continue;
        if (c.name == "minimize") c.name = "minimise";
        for (std::string w; words >> w;) c.args.push_back(w);
        auto where = [&] { return source + ":" + std::to_string(c.line) + ": " + c.name + ": "; };
        const CommandSpec* spec = nullptr;
        for (const CommandSpec& s : kCommands)
            if (c.name == s.name) spec = &s;
        if (!spec) throw Error(source + ":" + std::to_string(c.line) + ": unknown command '" + c.name + "'");
        std::string kinds = spec->args;
        std::size_t bar = kinds.find('|');
        std::size_t required = bar == std::string::npos ? kinds.size() : bar;
        if (bar != std::string::npos) kinds.erase(bar, 1);
        if (c.args.size() < required || c.args.size() > kinds.size())
            throw Error(where() + "expected " + std::to_string(required) +
                        (kinds.size() > required ? " to " + std::to_string(kinds.size()) : "") + " arguments, got " +
                        std::to_string(c.args.size()));
        for (std::size_t i = 0; i < c.args.size(); ++i) {
            double v = 0;
            if (kinds[i] == 'n' && !parse_number(c.args[i], v))
                throw Error(where() + "'" + c.args[i] + "' is not a number");
            if (kinds[i] == 'i' && (!parse_number(c.args[i], v) || v < 0 || v != std::floor(v) || v > 1e6))
                throw Error(where() + "'" + c.args[i] + "' is not a whole number");
        }
        if (std::string why = check_words(c); !why.empty()) throw Error(where() + why);
        script.commands.push_back(std::move(c));
    }
    return script;
}

Script load_script(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw file_error(path, "cannot open the script");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_script(text.str(), path);
}

ScriptRunner::ScriptRunner(Script script) : script_(std::move(script)) {}

void ScriptRunner::fail(const ScriptCommand& c, const std::string& what) const {
    throw Error(script_.source + ":" + std::to_string(c.line) + ": " + c.name + ": " + what);
}

void ScriptRunner::step(ViewerApp& app, double now) {
    for (;;) {
        if (until_) {
            if (!until_(app, now)) {
                if (now > deadline_) fail(*running_, "did not finish in time");
                return;
            }
            until_ = nullptr;
        }
        if (next_ >= script_.commands.size()) return;
        const ScriptCommand& c = script_.commands[next_++];
        running_ = &c;
        start(c, app, now);
        // Waiting commands need the main loop to run; so does everything after a quit.
        if (until_ || c.name == "quit") return;
    }
}

void ScriptRunner::start(const ScriptCommand& c, ViewerApp& app, double now) {
    const auto& a = c.args;
    auto wait_for = [&](double timeout, std::function<bool(ViewerApp&, double)> done) {
        until_ = std::move(done);
        deadline_ = now + timeout;
    };
    auto edit_tf = [&](const std::function<void(TransferFunction&)>& edit) {
        TransferFunction tf = app.volume_state(volume_).tf;
        edit(tf);
        app.set_tf(volume_, tf);
    };
    const std::string& n = c.name;
    if (n == "camera") {
        CameraParams p = app.camera();
        p.azimuth_deg = number(a[0]);
        p.elevation_deg = number(a[1]);
        if (a.size() > 2) {
            if (!(number(a[2]) > 0)) fail(c, "zoom must be positive");
            p.zoom = number(a[2]);
        }
        app.set_camera(p);
    } else if (n == "pan") {
        CameraParams p = app.camera();
        p.pan = {number(a[0]), number(a[1]), number(a[2])};
        app.set_camera(p);
    } else if (n == "drag") {
        DragButton b{};
        drag_button(a[0], b);
        const double x0 = number(a[1]), y0 = number(a[2]), x1 = number(a[3]), y1 = number(a[4]);
        const int steps = a.size() > 5 ? std::max(1, int(number(a[5]))) : 10;
        app.mouse_button(b.button, true, b.mods, x0, y0);
        auto k = std::make_shared<int>(0);
        // One step a picture: the next step once the last one is on screen (a draft).
        wait_for(kFrameTimeout, [=](ViewerApp& v, double) {
            if (!v.view_shown()) return false;
            const double t = double(++*k) / steps;
            v.mouse_move(x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            if (*k < steps) return false;
            v.mouse_button(b.button, false, b.mods, x1, y1);
            return true;
        });
    } else if (n == "orbit") {
        // A left drag across the window's middle at a steady speed, the mouse reporting
        // at `rate` Hz whatever the frames do, as a hand on a mouse would.
        const double pixels = number(a[0]), seconds = std::max(number(a[1]), 0.0);
        const double rate = a.size() > 2 ? number(a[2]) : 60;
        if (!(rate > 0)) fail(c, "the event rate must be positive");
        const VkExtent2D e = app.window_size();
        const double x0 = e.width / 2.0 - pixels / 2, y = e.height / 2.0;
        app.mouse_button(GLFW_MOUSE_BUTTON_LEFT, true, 0, x0, y);
        auto sent = std::make_shared<long>(0);
        wait_for(seconds + kFrameTimeout, [=](ViewerApp& v, double t) {
            const long due = std::min(long((t - now) * rate), long(seconds * rate));
            for (; *sent < due; ++*sent) {
                const double f = seconds > 0 ? double(*sent + 1) / (seconds * rate) : 1;
                v.mouse_move(x0 + std::min(f, 1.0) * pixels, y);
            }
            if (t - now < seconds) return false;
            v.mouse_button(GLFW_MOUSE_BUTTON_LEFT, false, 0, x0 + pixels, y);
            return true;
        });
    } else if (n == "wait-rendering") {
        const std::string q = a[0];
        wait_for(kFrameTimeout, [q](ViewerApp& v, double) {
            const std::optional<Quality> r = v.rendering();
            return r && q == quality_name(*r);
        });
    } else if (n == "crop") {
        if (a[0] == "off") {
            app.set_crop(volume_, std::nullopt);
        } else {
            const CropBox box = parse_crop(a[0], script_.source + ":" + std::to_string(c.line));
            const auto& dims = app.volume(volume_).dims;
            VoxelBox v;
            for (int k = 0; k < 3; ++k) {
                v.lo[k] = box.begin[k];
                v.hi[k] = box.end[k] > 0 ? box.end[k] : dims[k];  // an open end: the axis's end
            }
            app.set_crop(volume_, v);
        }
    } else if (n == "crop-face") {
        // Drags one face of the crop box to TO in SECONDS, a voxel at a time, as the slider
        // handle moves under the mouse.
        const int axis = a[0][0] - 'x';
        const bool hi = a[1] == "hi";
        const auto& dims = app.volume(volume_).dims;
        VoxelBox start = app.volume_state(volume_).crop.value_or(VoxelBox{{0, 0, 0}, dims});
        const double from = hi ? start.hi[axis] : start.lo[axis], to = number(a[2]);
        const double seconds = std::max(number(a[3]), 1e-3);
        const std::size_t vol = volume_;
        wait_for(seconds + kFrameTimeout, [=](ViewerApp& v, double t) {
            const double f = std::min((t - now) / seconds, 1.0);
            VoxelBox box = v.volume_state(vol).crop.value_or(start);
            const uint32_t at = uint32_t(std::lround(from + f * (to - from)));
            uint32_t& face = hi ? box.hi[axis] : box.lo[axis];
            if (face != at) {
                face = at;
                v.set_crop(vol, box);
            }
            return f >= 1;
        });
    } else if (n == "pane") {
        const std::string& w = a[0];
        app.set_pane(w == "sagittal" ? std::optional<int>(0) : w == "coronal" ? std::optional<int>(1)
                     : w == "axial"  ? std::optional<int>(2) : std::nullopt);
    } else if (n == "wait-full") {
        wait_for(kFrameTimeout, [](ViewerApp& v, double) { return v.full_shown(); });
    } else if (n == "scroll") {
        app.scroll(number(a[0]));
    } else if (n == "key") {
        press_script_key(app, a[0]);
    } else if (n == "volume") {
        std::size_t i = std::size_t(number(a[0]));
        if (i >= app.volume_count()) fail(c, "the scene has " + std::to_string(app.volume_count()) + " volume(s)");
        volume_ = i;
        app.select_volume(i);
    } else if (n == "tf") {
        app.set_tf(volume_, load_transfer_function(a[0]));
    } else if (n == "opacity") {
        edit_tf([&](TransferFunction& tf) { set_opacity_point(tf, float(number(a[0])), float(number(a[1]))); });
    } else if (n == "color") {
        edit_tf([&](TransferFunction& tf) {
            set_color_point(tf, float(number(a[0])), {float(number(a[1])), float(number(a[2])), float(number(a[3]))});
        });
    } else if (n == "window") {
        edit_tf([&](TransferFunction& tf) { set_tf_window(tf, {float(number(a[0])), float(number(a[1]))}); });
    } else if (n == "save-tf") {
        std::string json = transfer_function_to_json(app.volume_state(volume_).tf);
        write_file_atomically(a[0], std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(json.data()), json.size()));
    } else if (n == "visible") {
        std::size_t i = std::size_t(number(a[0]));
        if (i >= app.volume_count()) fail(c, "the scene has " + std::to_string(app.volume_count()) + " volume(s)");
        app.set_visible(i, on_off(a[1]));
    } else if (n == "spacing") {
        app.set_spacing(number(a[0]));
    } else if (n == "framebuffer") {
        app.set_framebuffer(*parse_framebuffer(a[0]));
    } else if (n == "encoding") {
        app.set_encoding(*parse_encoding(a[0]));
    } else if (n == "ui") {
        app.set_ui_visible(on_off(a[0]));
    } else if (n == "help") {
        app.set_help_visible(on_off(a[0]));
    } else if (n == "resize") {
        const uint32_t w = uint32_t(number(a[0])), h = uint32_t(number(a[1]));
        app.resize_window(w, h);
        wait_for(kWindowTimeout, [=](ViewerApp& v, double) {
            VkExtent2D win = v.window_size(), drawn = v.drawn_size();
            return win.width == w && win.height == h && drawn.width == w && drawn.height == h;
        });
    } else if (n == "minimise") {
        app.minimise();
        wait_for(kWindowTimeout, [start = now](ViewerApp& v, double t) {
            if (v.minimised()) return true;
            if (t - start < 1.0) return false;
            std::cout << "script: no window manager iconified the window (plain Xvfb has none); "
                         "the viewer behaves as if minimised\n";
            v.pretend_minimised(true);
            return true;
        });
    } else if (n == "restore") {
        app.pretend_minimised(false);
        app.restore();
        wait_for(kWindowTimeout, [](ViewerApp& v, double) { return !v.minimised(); });
    } else if (n == "wait") {
        const double end = now + number(a[0]);
        wait_for(number(a[0]) + kWindowTimeout, [end](ViewerApp&, double t) { return t >= end; });
    } else if (n == "wait-encode") {
        wait_for(kEncodeTimeout, [](ViewerApp& v, double) { return v.encodes_idle(); });
    } else if (n == "frames") {
        app.request_frames(uint32_t(number(a[0])));
        wait_for(kEncodeTimeout, [](ViewerApp& v, double) { return !v.frames_pending(); });
    } else if (n == "screenshot") {
        app.request_screenshot(a[0]);
        wait_for(kFrameTimeout, [](ViewerApp& v, double) { return !v.screenshot_pending(); });
    } else if (n == "print-camera") {
        const CameraParams& p = app.camera();
        char text[256];
        std::snprintf(text, sizeof text, "camera: --azimuth %.17g --elevation %.17g --zoom %.17g", p.azimuth_deg,
                      p.elevation_deg, p.zoom);
        std::cout << text;
        if (p.pan != glm::dvec3(0.0)) std::cout << " (pan " << p.pan.x << " " << p.pan.y << " " << p.pan.z << ")";
        std::cout << std::endl;
    } else if (n == "print-state") {
        const ViewerStats& s = app.stats();
        std::cout << "state: interactive " << (app.interactive() ? "yes" : "no") << ", spacing drawn "
                  << s.spacing_drawn << ", " << quality_name(s.quality) << " " << s.drawn_width << "x"
                  << s.drawn_height << ", " << s.render.planes << " slices, cut " << (app.cut() ? "on" : "off")
                  << ", caps " << (app.caps() ? "on" : "off")
                  << ", framebuffer " << framebuffer_name(app.framebuffer()) << ", encoding "
                  << encoding_name(app.encoding()) << std::endl;
    } else if (n == "quit") {
        app.quit();
    }
}

}  // namespace voltex
