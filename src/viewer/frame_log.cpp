#include "viewer/frame_log.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "util/atomic_file.h"
#include "util/statistics.h"

namespace voltex {
namespace {

double max_of(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

// Events arrive in serial order, so those still waiting are a suffix of the list.
void FrameLog::job_started(double t, uint64_t serial) {
    while (first_unstarted_ < events_.size() && events_[first_unstarted_].serial <= serial)
        events_[first_unstarted_++].started = t;
}

void FrameLog::shown(double t, uint64_t serial) {
    while (first_unshown_ < events_.size() && events_[first_unshown_].serial <= serial)
        events_[first_unshown_++].shown = t;
}

void FrameLog::write(const std::string& path, const std::string& device, double draft_target_ms) const {
    using nlohmann::json;
    json renders = json::array(), cancelled = json::array(), frames = json::array(), events = json::array();
    std::vector<double> ms_by[3];
    for (const StepDone& s : steps_) {
        ms_by[int(s.quality)].push_back(s.ms);
        renders.push_back({{"quality", quality_name(s.quality)},
                           {"width", s.width},
                           {"height", s.height},
                           {"spacing", s.spacing},
                           {"ms", s.ms},
                           {"start_ms", s.started_at * 1000},
                           {"parts", s.parts},
                           {"slices", s.info.planes},
                           {"draw_calls", s.info.draw_calls},
                           {"geometry_ms", s.info.geometry_ms},
                           {"serial", s.serial}});
    }
    for (const JobCancelled& c : cancelled_)
        cancelled.push_back({{"serial", c.serial},
                             {"quality", quality_name(c.quality)},
                             {"parts_done", c.parts_done},
                             {"parts_left", c.parts_left}});
    for (const LoggedFrame& f : frames_)
        frames.push_back({{"t_ms", f.t * 1000},
                          {"cpu_ms", f.cpu_ms},
                          {"quality", quality_name(f.quality)},
                          {"new_picture", f.new_picture},
                          {"serial", f.serial}});
    // An event waits "one draft frame" at most when the render that serves it starts no
    // later than the draft frame running when it came ends: that draft's render and its
    // present, which the loop does before it starts the next render. With no draft running
    // (the first input, or one during a refinement step), one median draft frame.
    std::vector<std::pair<double, double>> draft_frames;  // [start, presented]
    for (const StepDone& s : steps_) {
        if (s.quality != Quality::Draft) continue;
        double end = s.finished_at;
        for (const LoggedFrame& f : frames_)
            if (f.new_picture && f.serial == s.serial && f.t >= s.finished_at) {
                end = f.t;
                break;
            }
        draft_frames.push_back({s.started_at, end});
    }
    std::vector<double> frame_ms;
    for (auto [a, b] : draft_frames) frame_ms.push_back((b - a) * 1000);
    auto allowed_until = [&](double t) {
        for (auto [a, b] : draft_frames)
            if (a <= t && t <= b) return b;
        return t + median(frame_ms) / 1000;
    };
    std::size_t over_one_draft = 0;
    std::vector<double> waits, delays;
    for (const LoggedEvent& e : events_) {
        if (e.started >= 0 && (e.started - allowed_until(e.t)) * 1000 > kWaitSlackMs) ++over_one_draft;
        json j{{"t_ms", e.t * 1000}, {"cause", e.cause}, {"serial", e.serial}};
        if (e.started >= 0) {
            j["wait_ms"] = (e.started - e.t) * 1000;
            waits.push_back((e.started - e.t) * 1000);
        }
        if (e.shown >= 0) {
            j["delay_ms"] = (e.shown - e.t) * 1000;
            delays.push_back((e.shown - e.t) * 1000);
        }
        events.push_back(j);
    }
    // From the last input to the first present of its full-quality picture.
    double stop_to_full = -1;
    if (!events_.empty())
        for (const LoggedFrame& f : frames_)
            if (f.new_picture && f.quality == Quality::Full && f.serial >= events_.back().serial && f.t >= events_.back().t) {
                stop_to_full = (f.t - events_.back().t) * 1000;
                break;
            }
    json summary{{"device", device},
                 {"draft_target_ms", draft_target_ms},
                 {"drafts", ms_by[0].size()},
                 {"refined", ms_by[1].size()},
                 {"full", ms_by[2].size()},
                 {"cancelled", cancelled_.size()},
                 {"frames", frames_.size()},
                 {"events", events_.size()},
                 {"draft_median_ms", median(ms_by[0])},
                 {"draft_max_ms", max_of(ms_by[0])},
                 {"draft_frame_median_ms", median(frame_ms)},
                 {"refined_median_ms", median(ms_by[1])},
                 {"full_median_ms", median(ms_by[2])},
                 {"event_wait_median_ms", median(waits)},
                 {"event_wait_max_ms", max_of(waits)},
                 {"event_delay_median_ms", median(delays)},
                 {"event_delay_max_ms", max_of(delays)},
                 {"events_waiting_over_one_draft", over_one_draft},
                 {"wait_slack_ms", kWaitSlackMs},
                 {"last_input_to_full_ms", stop_to_full}};
    const json out{{"summary", summary}, {"renders", renders}, {"cancelled", cancelled}, {"frames", frames},
                   {"events", events}};
    const std::string text = out.dump(1) + "\n";
    write_file_atomically(path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace voltex
