// FrameLog: what `voltex view --stats FILE` records: every picture rendered (its quality,
// size, spacing and time), every frame presented (what it showed), and every input that
// changed the view, with how long it waited for a render to start and for its first
// picture to reach the screen (input to photon, up to the present that showed it).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "viewer/progressive_renderer.h"

namespace voltex {

struct LoggedEvent {
    double t = 0;         // seconds, the viewer's clock
    std::string cause;    // "drag", "scroll", "camera", "tf", "spacing", ...
    uint64_t serial = 0;  // the view serial it made
    double started = -1;  // a render that includes it began
    double shown = -1;    // its first picture was presented
};

struct LoggedFrame {
    double t = 0;
    double cpu_ms = 0;          // the present's own CPU time
    Quality quality = Quality::Full;  // of the picture on screen
    bool new_picture = false;   // the first present of that picture
    uint64_t serial = 0;        // the view it shows
};

// What "waiting no more than one draft frame" allows beyond that frame: the loop looks at
// finished parts every 2 ms, and recording the next draft's first part takes a few.
constexpr double kWaitSlackMs = 25;

class FrameLog {
public:
    void event(double t, const std::string& cause, uint64_t serial) { events_.push_back({t, cause, serial}); }
    // A job for views up to `serial` began at `t`.
    void job_started(double t, uint64_t serial);
    // A picture of views up to `serial` reached the screen at `t`.
    void shown(double t, uint64_t serial);
    void step(const StepDone& s) { steps_.push_back(s); }
    void cancelled(const JobCancelled& c) { cancelled_.push_back(c); }
    void frame(const LoggedFrame& f) { frames_.push_back(f); }

    // The JSON: {"summary": {...}, "renders": [...], "cancelled": [...], "frames": [...],
    // "events": [...]}; times in ms from the viewer's start. Written atomically.
    void write(const std::string& path, const std::string& device, double draft_target_ms) const;

private:
    std::vector<LoggedEvent> events_;
    std::vector<StepDone> steps_;
    std::vector<JobCancelled> cancelled_;
    std::vector<LoggedFrame> frames_;
    std::size_t first_unstarted_ = 0, first_unshown_ = 0;
};

}  // namespace voltex
