#include "viewer/camera_controller.h"

#include <algorithm>
#include <cmath>

#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_transform.hpp>

namespace voltex {
namespace {

constexpr double kMinZoom = 0.05, kMaxZoom = 50;
// Straight up or down the azimuth is undefined and the picture would spin: stop short.
constexpr double kMaxElevation = 89.5;

// Shoemake's arcball: a window point on a unit sphere filling the window's shorter side,
// in camera space (x right, y up, z towards the viewer).
glm::dvec3 arcball_point(double x, double y, uint32_t w, uint32_t h) {
    const double s = std::min(w, h);
    glm::dvec3 p((2 * x - w) / s, (h - 2 * y) / s, 0);
    const double r2 = p.x * p.x + p.y * p.y;
    if (r2 <= 1)
        p.z = std::sqrt(1 - r2);
    else
        p /= std::sqrt(r2);
    return p;
}

bool orbit(CameraController& c, double x, double y, const Camera& cam) {
    glm::dvec3 a = arcball_point(c.last_x, c.last_y, cam.width, cam.height);
    glm::dvec3 b = arcball_point(x, y, cam.width, cam.height);
    glm::dvec3 axis = glm::cross(a, b);
    if (glm::length(axis) < 1e-12) return false;
    const double angle = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    // The scene turns by `angle` about the axis; the eye turns the other way around it.
    glm::dvec3 world_axis = glm::normalize(axis.x * cam.right + axis.y * cam.up - axis.z * cam.forward);
    glm::dvec3 to_eye = glm::dvec3(glm::rotate(glm::dmat4(1.0), -angle, world_axis) *
                                   glm::dvec4(-cam.forward, 0.0));
    // Inverse of make_orbit_camera's to_eye = (cos el sin az, -cos el cos az, sin el).
    double el = glm::degrees(std::asin(std::clamp(to_eye.z, -1.0, 1.0)));
    double az = glm::degrees(std::atan2(to_eye.x, -to_eye.y));
    c.params.azimuth_deg = az;
    c.params.elevation_deg = std::clamp(el, -kMaxElevation, kMaxElevation);
    return true;
}

}  // namespace

DragMode drag_mode_for(int glfw_button, bool shift) {
    switch (glfw_button) {
        case GLFW_MOUSE_BUTTON_LEFT: return shift ? DragMode::Pan : DragMode::Orbit;
        case GLFW_MOUSE_BUTTON_RIGHT: return DragMode::Zoom;
        case GLFW_MOUSE_BUTTON_MIDDLE: return DragMode::Pan;
        default: return DragMode::None;
    }
}

void begin_drag(CameraController& c, DragMode mode, double x, double y) {
    c.mode = mode;
    c.last_x = x;
    c.last_y = y;
}

bool drag_to(CameraController& c, double x, double y, const Camera& cam, double radius) {
    const double dx = x - c.last_x, dy = y - c.last_y;
    if (c.mode == DragMode::None || (dx == 0 && dy == 0)) return false;
    bool changed = false;
    switch (c.mode) {
        case DragMode::Orbit: changed = orbit(c, x, y, cam); break;
        case DragMode::Zoom:  // up zooms in, 200 pixels by a factor e
            c.params.zoom = std::clamp(c.params.zoom * std::exp(-dy / 200), kMinZoom, kMaxZoom);
            changed = true;
            break;
        case DragMode::Pan: {
            // World size of a pixel at the orbit centre; the scene follows the mouse.
            const double per_pixel = 2 * radius / (c.params.zoom * std::min(cam.width, cam.height));
            c.params.pan += (-dx * cam.right + dy * cam.up) * per_pixel;
            changed = true;
            break;
        }
        case DragMode::None: break;
    }
    c.last_x = x;
    c.last_y = y;
    return changed;
}

void end_drag(CameraController& c) { c.mode = DragMode::None; }

bool scroll_zoom(CameraController& c, double clicks) {
    if (clicks == 0) return false;
    c.params.zoom = std::clamp(c.params.zoom * std::pow(1.1, clicks), kMinZoom, kMaxZoom);
    return true;
}

void reset_view(CameraController& c) {
    c.params = c.home;
    c.mode = DragMode::None;
}

}  // namespace voltex
