// BackgroundEncoder: makes volumes' textures again (make_textures: classify or quantise, plan
// bricks, encode) on its own thread, using the worker pool, so that a TF edit that needs new
// textures or the encoding switch never freezes the window.
//
// Requests are kept per volume and only the newest counts: a new request for a volume
// cancels the encode in progress for it (through its CancelToken) and replaces any request
// still waiting. Finished results are collected by the UI thread, which uploads them.
#pragma once
#include <condition_variable>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "scene/prepared_scene.h"

namespace voltex {

struct EncodeRequest {
    std::size_t volume = 0;
    TextureRequest textures;
};

struct EncodeResult {
    std::size_t volume = 0;
    VolumeTextures textures;
};

struct EncodeStatus {
    bool busy = false;        // something is queued, running, or waiting to be collected
    std::size_t volume = 0;   // the one running
    std::string stage;        // "classifying", "encoding"; empty when nothing runs
    double fraction = 0;      // of that stage
    std::size_t queued = 0;   // requests waiting behind it
    std::size_t cancelled = 0;  // encodes abandoned for a newer request, since the start
};

class BackgroundEncoder {
public:
    // `volumes[i]` is volume i; make_textures reads only the parts of it that never change
    // once prepared, so the UI thread may draw it meanwhile. The volumes must outlive the
    // encoder. The pool is used by this encoder's thread only from now on. `wake` (may be
    // empty) is called from that thread when a result is ready, e.g. glfwPostEmptyEvent.
    BackgroundEncoder(std::vector<const PreparedVolume*> volumes, PrepareOptions options, WorkerPool& pool,
                      std::function<void()> wake);
    ~BackgroundEncoder();  // cancels what runs and joins the thread
    BackgroundEncoder(const BackgroundEncoder&) = delete;
    BackgroundEncoder& operator=(const BackgroundEncoder&) = delete;

    void submit(EncodeRequest request);

    // Results that are still the newest for their volume. Rethrows an error of the thread.
    std::vector<EncodeResult> take_finished();

    EncodeStatus status() const;

private:
    void run();

    std::vector<const PreparedVolume*> volumes_;
    PrepareOptions options_;
    WorkerPool& pool_;
    std::function<void()> wake_;

    mutable std::mutex mutex_;
    std::condition_variable work_;
    std::map<std::size_t, EncodeRequest> waiting_;  // newest request per volume
    std::map<std::size_t, uint64_t> newest_;        // generation of the newest request per volume
    uint64_t next_generation_ = 1;
    bool running_ = false;
    std::size_t running_volume_ = 0;
    uint64_t running_generation_ = 0;
    std::shared_ptr<CancelToken> running_cancel_;
    std::string stage_;
    double fraction_ = 0;
    std::size_t cancelled_ = 0;
    std::vector<EncodeResult> finished_;
    std::exception_ptr error_;
    bool stopping_ = false;
    std::thread thread_;  // last: starts after everything above exists
};

}  // namespace voltex
