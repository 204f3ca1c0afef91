// What every benchmark table states about how it was measured (docs/architecture.md, section 7), and
// small helpers the bench commands share.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "render/camera.h"
#include "util/statistics.h"  // median, which every benchmark reports

namespace voltex {

// "CPU: ..., N hardware threads; compiler: g++ 12.2.0; flags: Release: -O3 -DNDEBUG".
std::string machine_description();

// "1,2,4": thread counts from 1 to 1024; throws voltex::Error naming --threads otherwise.
std::vector<unsigned> parse_threads(const std::string& s);

// A data path as a benchmark table shows it: relative to the source tree where it lies in it
// or beside it (build/data/..., ../shared/data/...), so tables committed to docs/ name no
// machine's folders; other paths (Debian's /usr/share/...) as they are.
std::string shown_path(const std::string& path);

// The camera of orbit frame `frame` of `frames`: frame 0 (the warm-up) and 1 at the scene's
// azimuth, each later frame 360 / frames degrees further.
CameraParams orbit_frame(CameraParams camera, uint32_t frame, uint32_t frames);

// "F.png" -> "F-suffix.png"
std::string with_suffix(const std::string& path, const std::string& suffix);

}  // namespace voltex
