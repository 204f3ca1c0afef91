// Orbit camera around the scene centre. Azimuth turns about the world z axis (0 looks from -y
// towards +y), elevation lifts towards +z, zoom 1 fits the scene's bounding sphere in the view.
// Matrices follow Vulkan conventions: depth 0..1, y down in clip space, so image row 0 is the
// top of the picture.
#pragma once
#include <cstdint>

#include <glm/glm.hpp>

namespace voltex {

struct CameraParams {
    double azimuth_deg = 30;
    double elevation_deg = 20;
    double zoom = 1;
    double fov_deg = 30;          // vertical field of view (perspective)
    bool orthographic = false;
    glm::dvec3 pan{0.0};          // world-space shift of the orbit centre
};

struct Camera {
    glm::dvec3 eye{0.0}, forward{0, 1, 0}, up{0, 0, 1}, right{1, 0, 0};
    glm::dmat4 view{1.0}, proj{1.0}, view_proj{1.0};
    bool orthographic = false;
    double near_plane = 0.1, far_plane = 10;
    uint32_t width = 1, height = 1;
};

// `centre` and `radius`: the scene's bounding sphere. Throws voltex::Error for values that
// make no image (zoom <= 0, fov outside (0, 180), zero-sized image, non-finite input).
Camera make_orbit_camera(const CameraParams& p, glm::dvec3 centre, double radius,
                         uint32_t width, uint32_t height);

struct Ray {
    glm::dvec3 origin, dir;  // dir normalised; origin on the near plane
};
// The ray through the centre of pixel (px, py), row 0 at the top.
Ray pixel_ray(const Camera& c, uint32_t px, uint32_t py);

}  // namespace voltex
