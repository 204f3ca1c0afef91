// The peer renderer a user would pick instead: VTK's ray casters, run by scripts/vtk_peer.py
// (python3-vtk9 under xvfb-run) as a child process that `voltex bench render --peers` feeds
// one frame at a time, so that VTK's frames interleave with voltex's (the protocol is in the
// script's header).
#pragma once
#include <string>
#include <sys/types.h>

#include <nlohmann/json.hpp>

#include "render/camera.h"

namespace voltex {

class VtkPeer {
public:
    // Starts the script and sends `job`; throws voltex::Error with the script's own message
    // (or why it could not start: xvfb-run or python3-vtk9 missing). Its stderr goes to
    // `log_path`.
    VtkPeer(const nlohmann::json& job, const std::string& log_path);
    ~VtkPeer();
    VtkPeer(const VtkPeer&) = delete;
    VtkPeer& operator=(const VtkPeer&) = delete;

    const nlohmann::json& hello() const { return hello_; }  // the job's answer (VTK version, GL renderer)

    // Renders one frame with `renderer` ("fixed-point" or "gpu") from `cam`; writes `png`
    // when not empty. Returns the frame's milliseconds as the script timed them.
    double frame(const std::string& renderer, const Camera& cam, double fov_deg, const std::string& png);

private:
    nlohmann::json request(const nlohmann::json& j);
    pid_t pid_ = -1;
    int to_ = -1, from_ = -1;
    std::string pending_;  // bytes read past the last line
    std::string log_;
    nlohmann::json hello_;
};

// The camera in VTK's terms (position, focal point, view up, vertical view angle, parallel
// scale, clipping range).
nlohmann::json vtk_camera(const Camera& cam, double fov_deg);

}  // namespace voltex
