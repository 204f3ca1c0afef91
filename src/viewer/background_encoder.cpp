#include "viewer/background_encoder.h"

namespace voltex {

BackgroundEncoder::BackgroundEncoder(std::vector<const PreparedVolume*> volumes, PrepareOptions options,
                                     WorkerPool& pool, std::function<void()> wake)
    : volumes_(std::move(volumes)), options_(std::move(options)), pool_(pool), wake_(std::move(wake)),
      thread_([this] {
          lower_thread_priority();  // the viewer's rendering comes first
          run();
      }) {}

BackgroundEncoder::~BackgroundEncoder() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        if (running_cancel_) running_cancel_->cancel();
    }
    work_.notify_all();
    thread_.join();
}

void BackgroundEncoder::submit(EncodeRequest request) {
    if (request.volume >= volumes_.size() || !volumes_[request.volume]->editable())
        throw Error("view: volume " + std::to_string(request.volume) + " cannot be classified again");
    {
        std::lock_guard lock(mutex_);
        const std::size_t v = request.volume;
        newest_[v] = next_generation_++;
        if (running_ && running_volume_ == v && running_cancel_) running_cancel_->cancel();
        waiting_[v] = std::move(request);
    }
    work_.notify_all();
}

std::vector<EncodeResult> BackgroundEncoder::take_finished() {
    std::lock_guard lock(mutex_);
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    return std::exchange(finished_, {});
}

EncodeStatus BackgroundEncoder::status() const {
    std::lock_guard lock(mutex_);
    EncodeStatus s;
    s.busy = running_ || !waiting_.empty() || !finished_.empty();
    s.volume = running_volume_;
    s.stage = running_ ? stage_ : "";
    s.fraction = fraction_;
    s.queued = waiting_.size();
    s.cancelled = cancelled_;
    return s;
}

void BackgroundEncoder::run() {
    std::unique_lock lock(mutex_);
    for (;;) {
        work_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
        if (stopping_) return;
        EncodeRequest req = std::move(waiting_.begin()->second);
        waiting_.erase(waiting_.begin());
        running_ = true;
        running_volume_ = req.volume;
        running_generation_ = newest_[req.volume];
        running_cancel_ = std::make_shared<CancelToken>();
        stage_ = "classifying";
        fraction_ = 0;
        auto cancel = running_cancel_;
        lock.unlock();

        std::optional<VolumeTextures> enc;
        std::exception_ptr error;
        try {
            enc = make_textures(*volumes_[req.volume], req.textures, options_, pool_, cancel.get(),
                                [&](const char* stage, double fraction) {
                                    std::lock_guard progress_lock(mutex_);
                                    stage_ = stage;
                                    fraction_ = fraction;
                                });
        } catch (...) {
            error = std::current_exception();
        }

        lock.lock();
        running_ = false;
        running_cancel_.reset();
        if (error) {
            error_ = error;
        } else if (enc && newest_[req.volume] == running_generation_) {
            finished_.push_back({req.volume, std::move(*enc)});
        } else {
            ++cancelled_;  // cancelled, or finished just as a newer request came in
        }
        if (wake_) wake_();
    }
}

}  // namespace voltex
