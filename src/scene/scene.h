// Scene: what to show and how — volumes with their files, transfer functions, encodings and
// placement; the camera; image size and render settings. Read from a JSON file
// (assets/scenes/*.json show the format), from the built-in default, and overridden by
// command-line options.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "codec/texture_encoding.h"
#include "render/camera.h"
#include "render/render_modes.h"
#include "render/renderer.h"
#include "scene/bricking.h"
#include "volume/raw_reader.h"

namespace voltex {

// Voxel index ranges [begin, end) of the file's grid on each axis. Only the box is classified,
// encoded and drawn, and it stays where it lay in the whole volume (it is not re-centred).
struct CropBox {
    std::array<uint32_t, 3> begin{0, 0, 0}, end{0, 0, 0};
    bool operator==(const CropBox&) const = default;
};

// "X0:X1,Y0:Y1,Z0:Z1" (an empty bound: the axis's start or end, so ":" keeps the whole axis).
// Bounds are checked against a volume's dims when it is read. Throws voltex::Error naming
// `source`.
CropBox parse_crop(const std::string& text, const std::string& source);

// "NX,NY,NZ,D": keep n.p + d >= 0; normalised so that d is in world units. Throws naming `source`.
ClipPlane parse_clip_plane(const std::string& text, const std::string& source);

// "sagittal", "coronal", "axial" (normal x, y, z through the scene's centre) or "NX,NY,NZ,D".
SectionSpec parse_section(const std::string& text, const std::string& source);
// The camera that looks straight at a named section (orthographic; unchanged for a plane).
void aim_at_section(const SectionSpec& s, CameraParams& cam);

// Where volumes sit in the world. centre: each volume's centre at its `translate`, its axes
// the world's (the file's orientation unused). file: where the file's header puts it
// (Volume::index_to_patient, patient space LPS in mm), then moved by translate/rotate/scale.
// auto: file when the scene has several volumes and every one carries a world frame, else
// centre.
enum class Placement { Auto, Centre, File };
const char* placement_name(Placement p);  // "auto", "centre", "file"
std::optional<Placement> parse_placement(const std::string& s);

struct VolumeSpec {
    std::string path;                  // absolute, or relative to the working directory
    std::optional<RawOptions> raw;     // how to read a .raw / .raw.gz file (TIFF stacks: spacing)
    std::string series;                // DICOM folder: SeriesInstanceUID or 1-based index
    std::string tf;                    // preset name or file; empty: default for the type
    std::optional<Encoding> encoding;  // empty: auto (resolve_encoding)
    Bc3Quality quality = Bc3Quality::Balanced;
    double rescale_slope = 1, rescale_intercept = 0;  // value' = slope * value + intercept
    glm::dvec3 translate{0.0};         // world position of the volume's centre
    glm::dvec3 rotate_axis{0, 0, 1};
    double rotate_deg = 0;
    glm::dvec3 scale{1.0};
    std::optional<CropBox> crop;       // applied to the file's grid, before resampling
    std::optional<std::array<uint32_t, 3>> resample;  // resample to these dims after reading
    BrickingSpec bricking;             // default: one brick unless the device needs more
    bool visible = true;
    // Centre or File once prepare_scene has resolved the scene's placement (Auto: centre).
    Placement placement = Placement::Auto;
};

struct RenderSpec {
    uint32_t width = 512, height = 512;
    double spacing = 0.5;              // slice spacing in voxels of the finest volume
    std::optional<FramebufferFormat> framebuffer;  // empty: auto (render/blend_probe.h)
    Shading shading;                   // off by default
    bool preintegrated = true;         // scalar encodings: pre-integrated classification
    uint32_t steps_per_slice = 0;      // composite: steps a slice stands for; 0: by the spacing (steps_per_slice_at)
    BlendMode blend = BlendMode::Composite;
    Compositing compositing;           // composite blending: order and early termination
    uint32_t occupancy_cell = 16;      // empty-space skipping cells (voxels, multiple of 4); 0: off
    std::optional<WindowLevel> window_level;  // MIP/MinIP/average: grayscale instead of the TF
    glm::vec3 background{0.0f};
    unsigned threads = 0;              // 0: hardware concurrency
    std::optional<uint64_t> budget;    // device-memory budget in bytes
    std::string device;                // Vulkan device index or name substring
    std::string cache_dir;             // encoded-texture cache (--cache DIR); empty: none
    std::vector<ClipPlane> clip_planes;  // world space (render/render_modes.h); at most 6
    bool cap_clip_planes = false;        // each plane shows the section where it cuts (scalar encodings)
    std::optional<SectionSpec> section;  // a section view instead of the volume rendering
};

struct Scene {
    std::vector<VolumeSpec> volumes;
    Placement placement = Placement::Auto;
    CameraParams camera;
    RenderSpec render;
    std::string source = "<built-in default scene>";
};

// Parses scene JSON; relative volume and TF paths are taken relative to `base_dir`.
Scene parse_scene(const std::string& json_text, const std::string& source, const std::string& base_dir);
Scene load_scene_file(const std::string& path);

// The built-in default scene: the CT head shipped in assets/volumes.
Scene default_scene();

// The default TF for a volume: the CT preset for 16-bit data whose values reach below zero
// (signed samples, or a rescale to Hounsfield units), grayscale otherwise.
std::string default_tf_for(const Volume& v);

// The encoding a volume gets: its own, or for auto bc3-gradient when shading is on and bc4
// when it is off.
Encoding resolve_encoding(const VolumeSpec& v, const RenderSpec& r);

// "768MiB", "2GiB", "1.5GB", "123456" -> bytes. Throws voltex::Error naming `option`.
uint64_t parse_size(const std::string& text, const std::string& option);
std::string format_bytes(uint64_t bytes);  // "12.0 MiB"

}  // namespace voltex
