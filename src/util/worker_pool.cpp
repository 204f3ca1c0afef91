#include "util/worker_pool.h"

#include <algorithm>
#include <chrono>
#include <exception>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace voltex {

struct WorkerPool::Job {
    std::size_t count = 0, chunk = 1, chunks = 0;
    const std::function<void(std::size_t, std::size_t)>* body = nullptr;
    const CancelToken* cancel = nullptr;
    std::atomic<std::size_t> next{0};       // next chunk to claim
    std::atomic<std::size_t> done{0};       // chunks finished (or skipped by cancellation)
    std::atomic<unsigned> active{0};        // threads inside run_chunks
    std::atomic<bool> cancelled{false};
    std::mutex error_mutex;
    std::exception_ptr error;
};

void lower_thread_priority() {
#ifdef __linux__
    // On Linux the nice value is per thread: PRIO_PROCESS with a thread id sets that thread's.
    // Failing to lower it (a sandbox) is harmless: the work only competes as before.
    (void)setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), 10);
#endif
}

WorkerPool::WorkerPool(unsigned threads) : WorkerPool(threads, false) {}

WorkerPool::WorkerPool(unsigned threads, bool background) {
    if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
    thread_count_ = threads;
    for (unsigned i = 1; i < threads; ++i)
        threads_.emplace_back([this, background] {
            if (background) lower_thread_priority();
            worker_loop();
        });
}

WorkerPool::~WorkerPool() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
    }
    wake_.notify_all();
    for (auto& t : threads_) t.join();
}

bool WorkerPool::run_one_chunk(Job& job) {
    std::size_t c = job.next.fetch_add(1);
    if (c >= job.chunks) return false;
    if (job.cancelled.load() || (job.cancel && job.cancel->is_cancelled())) {
        job.cancelled.store(true);
    } else {
        try {
            std::size_t begin = c * job.chunk;
            (*job.body)(begin, std::min(job.count, begin + job.chunk));
        } catch (...) {
            std::lock_guard lock(job.error_mutex);
            if (!job.error) job.error = std::current_exception();
            job.cancelled.store(true);
        }
    }
    job.done.fetch_add(1);
    return true;
}

void WorkerPool::run_chunks(Job& job) {
    while (run_one_chunk(job)) {
    }
}

void WorkerPool::worker_loop() {
    std::size_t seen = 0;
    for (;;) {
        Job* job;
        {
            std::unique_lock lock(mutex_);
            wake_.wait(lock, [&] { return stopping_ || (job_ && generation_ != seen); });
            if (stopping_) return;
            seen = generation_;
            job = job_;
            job->active.fetch_add(1);
        }
        run_chunks(*job);
        job->active.fetch_sub(1);
    }
}

bool WorkerPool::parallel_for(std::size_t count, std::size_t chunk,
                              const std::function<void(std::size_t, std::size_t)>& body,
                              const CancelToken* cancel, const ProgressFn& progress) {
    if (count == 0) return !(cancel && cancel->is_cancelled());
    Job job;
    job.count = count;
    job.chunk = std::max<std::size_t>(1, chunk);
    job.chunks = (count + job.chunk - 1) / job.chunk;
    job.body = &body;
    job.cancel = cancel;
    if (!threads_.empty() && job.chunks > 1) {
        std::lock_guard lock(mutex_);
        job_ = &job;
        ++generation_;
    }
    wake_.notify_all();

    if (progress) {
        // The calling thread reports progress between its own chunks: no timer thread.
        auto last = std::chrono::steady_clock::now();
        while (run_one_chunk(job)) {
            auto now = std::chrono::steady_clock::now();
            if (now - last > std::chrono::milliseconds(50)) {
                progress(job.done.load(), job.chunks);
                last = now;
            }
        }
    } else {
        run_chunks(job);
    }

    // Wait for the background threads to finish the chunks they claimed.
    while (job.done.load() < job.chunks) std::this_thread::yield();
    {
        std::lock_guard lock(mutex_);
        job_ = nullptr;
    }
    while (job.active.load() != 0) std::this_thread::yield();
    if (progress) progress(job.chunks, job.chunks);
    if (job.error) std::rethrow_exception(job.error);
    return !job.cancelled.load();
}

}  // namespace voltex
