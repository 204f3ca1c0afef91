// Scenes for render tests: volumes already in memory prepared as prepare_scene would prepare
// them from files, and transfer functions written to the test's output folder.
#pragma once
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "scene/prepared_scene.h"
#include "test_support.h"

namespace voltex::test {

// `json` written as output_dir()/NAME.json; returns the path (a scene's "tf").
inline std::string write_tf(const std::string& name, const std::string& json) {
    std::string path = output_dir() + "/" + name + ".json";
    std::ofstream(path) << json;
    return path;
}

inline PreparedScene scene_of(std::vector<std::pair<VolumeSpec, Volume>> vols, const CameraParams& cam,
                              const RenderSpec& render, WorkerPool& pool, const PrepareOptions& options = {}) {
    PreparedScene s;
    s.scene.camera = cam;
    s.scene.render = render;
    s.scene.source = "test scene";
    for (auto& [spec, vol] : vols) {
        s.scene.volumes.push_back(spec);
        s.volumes.push_back(prepare_volume(spec, std::move(vol), render, pool, options));
    }
    update_bounds(s);
    return s;
}

inline PreparedScene scene_of(const VolumeSpec& spec, Volume vol, const CameraParams& cam, const RenderSpec& render,
                              WorkerPool& pool, const PrepareOptions& options = {}) {
    std::vector<std::pair<VolumeSpec, Volume>> vols;
    vols.emplace_back(spec, std::move(vol));
    return scene_of(std::move(vols), cam, render, pool, options);
}

}  // namespace voltex::test
