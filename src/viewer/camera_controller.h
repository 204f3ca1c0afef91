// Mouse control of the orbit camera: left-drag turns it (arcball), right-drag or the wheel
// zooms, middle-drag or shift+left-drag pans, reset returns to the scene's camera.
//
// The state stays a CameraParams (azimuth, elevation, zoom, pan), so every view the mouse
// reaches can be rendered again with `voltex render --azimuth A --elevation E --zoom Z`. The
// arcball's rotation is therefore applied to the view direction and its roll dropped.
#pragma once
#include "render/camera.h"

namespace voltex {

enum class DragMode { None, Orbit, Zoom, Pan };

struct CameraController {
    CameraParams home;    // what reset() returns to
    CameraParams params;  // what is drawn
    DragMode mode = DragMode::None;
    double last_x = 0, last_y = 0;  // window pixels of the previous mouse event
};

// Left: orbit (shift: pan); right: zoom; middle: pan. GLFW button numbers.
DragMode drag_mode_for(int glfw_button, bool shift);

void begin_drag(CameraController& c, DragMode mode, double x, double y);
// Moves the camera for a mouse move to (x, y). `cam` is the camera now drawn (its axes and
// image size), `radius` the scene's bounding radius. Returns true if the camera changed.
bool drag_to(CameraController& c, double x, double y, const Camera& cam, double radius);
void end_drag(CameraController& c);

// Wheel: positive clicks zoom in, 10 % a click. Returns true if the camera changed.
bool scroll_zoom(CameraController& c, double clicks);

void reset_view(CameraController& c);

}  // namespace voltex
