// WorkerPool: a fixed set of threads that run index ranges of one job at a time.
//
// Used by classification, the texture encoders and the reference renderer. Work is split into
// chunks that each write a disjoint part of the caller's output buffer, so results are
// byte-identical for every thread count. A CancelToken lets the viewer abandon an encode when the transfer function changes
// again; the job then stops at the next chunk boundary and parallel_for reports it.
#pragma once
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace voltex {

struct CancelToken {
    std::atomic<bool> cancelled{false};
    void cancel() { cancelled.store(true, std::memory_order_relaxed); }
    bool is_cancelled() const { return cancelled.load(std::memory_order_relaxed); }
};

// Called with (chunks done, chunks total) from the calling thread, at most about 20 times a
// second, while a job runs.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

// Lowers the calling thread's scheduling priority (nice 10 on Linux; nothing elsewhere).
void lower_thread_priority();

class WorkerPool {
public:
    // threads == 0: std::thread::hardware_concurrency(). The calling thread also works, so a
    // pool of N runs N-1 background threads.
    explicit WorkerPool(unsigned threads = 0);
    // The same, its threads at a lower scheduling priority (nice 10 on Linux) when
    // `background`: work that must give way to what the user waits for (the viewer's
    // re-encodes, against its rendering).
    WorkerPool(unsigned threads, bool background);
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    unsigned thread_count() const { return thread_count_; }

    // Runs body(begin, end) over [0, count) in chunks of `chunk` indices. Returns false if
    // `cancel` was set before every chunk ran (output then partial), true otherwise.
    // Exceptions thrown by body are rethrown here (the first one).
    bool parallel_for(std::size_t count, std::size_t chunk,
                      const std::function<void(std::size_t, std::size_t)>& body,
                      const CancelToken* cancel = nullptr, const ProgressFn& progress = {});

private:
    struct Job;
    void worker_loop();
    static bool run_one_chunk(Job& job);  // false when no chunk was left to claim
    static void run_chunks(Job& job);

    unsigned thread_count_;
    std::vector<std::thread> threads_;
    std::mutex mutex_;
    std::condition_variable wake_;
    Job* job_ = nullptr;
    std::size_t generation_ = 0;
    bool stopping_ = false;
};

}  // namespace voltex
