#include "render/camera.h"

#include <cmath>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "util/error.h"

namespace voltex {

Camera make_orbit_camera(const CameraParams& p, glm::dvec3 centre, double radius,
                         uint32_t width, uint32_t height) {
    if (!(p.zoom > 0) || !std::isfinite(p.zoom))
        throw Error("--zoom: must be a positive number, got " + std::to_string(p.zoom));
    if (!(p.fov_deg > 0 && p.fov_deg < 180))
        throw Error("camera fov: must lie in (0, 180) degrees, got " + std::to_string(p.fov_deg));
    if (!std::isfinite(p.azimuth_deg) || !std::isfinite(p.elevation_deg))
        throw Error("--azimuth/--elevation: must be finite numbers");
    if (width == 0 || height == 0) throw Error("--width/--height: image size must be positive");
    if (!(radius > 0) || !std::isfinite(radius)) radius = 1;

    Camera c;
    c.width = width;
    c.height = height;
    c.orthographic = p.orthographic;
    const double az = glm::radians(p.azimuth_deg), el = glm::radians(p.elevation_deg);
    glm::dvec3 to_eye(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
    c.forward = -glm::normalize(to_eye);
    // Straight up or down, world z is parallel to the view direction: use y as the up hint.
    glm::dvec3 up_hint = std::abs(c.forward.z) > 0.999999 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    c.right = glm::normalize(glm::cross(c.forward, up_hint));
    c.up = glm::cross(c.right, c.forward);

    const double aspect = double(width) / double(height);
    const double half_fov = glm::radians(p.fov_deg) / 2;
    glm::dvec3 target = centre + p.pan;
    double distance;
    if (p.orthographic) {
        distance = 2 * radius;  // any distance outside the sphere gives the same picture
        c.eye = target - c.forward * distance;
        double half_h = radius / p.zoom, half_w = half_h * aspect;
        c.near_plane = distance - radius * 1.01;
        c.far_plane = distance + radius * 1.01;
        c.proj = glm::orthoRH_ZO(-half_w, half_w, -half_h, half_h, c.near_plane, c.far_plane);
    } else {
        // Fit the sphere into the narrower of the two fields of view.
        double fit_half = aspect < 1 ? std::atan(std::tan(half_fov) * aspect) : half_fov;
        distance = radius / std::sin(fit_half) / p.zoom;
        c.eye = target - c.forward * distance;
        c.near_plane = std::max(distance - radius * 1.01, radius * 1e-3);
        c.far_plane = distance + radius * 1.01;
        c.proj = glm::perspectiveRH_ZO(2 * half_fov, aspect, c.near_plane, c.far_plane);
    }
    c.proj[1][1] *= -1;  // Vulkan clip space has y pointing down
    c.view = glm::lookAtRH(c.eye, c.eye + c.forward, c.up);
    c.view_proj = c.proj * c.view;
    return c;
}

Ray pixel_ray(const Camera& c, uint32_t px, uint32_t py) {
    const glm::dmat4 inv = glm::inverse(c.view_proj);
    double x = 2.0 * (px + 0.5) / c.width - 1.0;
    double y = 2.0 * (py + 0.5) / c.height - 1.0;
    glm::dvec4 n = inv * glm::dvec4(x, y, 0.0, 1.0);
    glm::dvec4 f = inv * glm::dvec4(x, y, 1.0, 1.0);
    glm::dvec3 pn = glm::dvec3(n) / n.w, pf = glm::dvec3(f) / f.w;
    return {pn, glm::normalize(pf - pn)};
}

}  // namespace voltex
