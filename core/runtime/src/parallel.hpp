// loopfield — parallel loops over [0, count): on a ThreadPool kept by whoever loops often (a bake
// per output frame, a Field per decoded frame, an encoder per frame group), or on short-lived
// threads for a loop run once. Private to core.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace loopfield::detail {

inline int resolve_threads(int requested) {
    if (requested > 0) return requested;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

/// Threads that stay alive between loops, so a loop costs a wake-up rather than thread starts, and
/// what a worker keeps per thread (its zstd contexts, its scratch) survives from one loop to the next.
/// The calling thread works too: ThreadPool(n) starts n - 1 threads. A loop asked for while the pool
/// runs another (from a second thread, or from inside a loop body) runs on the calling thread alone,
/// with the same results.
class ThreadPool {
public:
    /// threads = 0: all hardware threads; 1 starts none.
    explicit ThreadPool(int threads) {
        const int total = resolve_threads(threads);
        workers_.reserve(std::size_t(total - 1));
        for (int w = 1; w < total; ++w) workers_.emplace_back([this] { worker_loop(); });
    }
    ~ThreadPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (std::thread& t : workers_) t.join();
    }
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threads() const { return int(workers_.size()) + 1; }

    /// Calls body(i) for each i in [0, count), handing the next i to whichever thread is free: for
    /// items of uneven cost. After an exception no new item starts; the first one is rethrown.
    template <class Body>
    void for_each(std::size_t count, const Body& body) {
        run(count, [](const void* context, std::size_t i) { (*static_cast<const Body*>(context))(i); }, &body);
    }

    /// Calls body(begin, end) on threads() disjoint chunks covering [0, count) (fewer when count is
    /// smaller). Each element is processed by exactly one call, so per-element results do not depend
    /// on the thread count. The first exception thrown by a chunk is rethrown.
    template <class Body>
    void for_chunks(std::size_t count, const Body& body) {
        const std::size_t chunks = std::min<std::size_t>(std::size_t(threads()), std::max<std::size_t>(count, 1));
        for_each(chunks, [&](std::size_t c) { body(count * c / chunks, count * (c + 1) / chunks); });
    }

private:
    using Call = void (*)(const void* context, std::size_t i);

    void run(std::size_t count, Call call, const void* context) {
        bool idle = false;
        if (workers_.empty() || count <= 1 || !busy_.compare_exchange_strong(idle, true)) {
            for (std::size_t i = 0; i < count; ++i) call(context, i);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            call_ = call;
            context_ = context;
            count_ = count;
            next_.store(0);
            error_ = nullptr;
            running_ = int(workers_.size());
            ++generation_;
        }
        wake_.notify_all();
        work();
        std::exception_ptr error;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            done_.wait(lock, [&] { return running_ == 0; });
            error = error_;
        }
        busy_.store(false);
        if (error) std::rethrow_exception(error);
    }

    // Takes items of the current loop until none are left.
    void work() {
        for (std::size_t i; (i = next_.fetch_add(1)) < count_;) {
            try {
                call_(context_, i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!error_) error_ = std::current_exception();
                next_.store(count_);
            }
        }
    }

    void worker_loop() {
        std::uint64_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
            }
            work();
            std::lock_guard<std::mutex> lock(mutex_);
            if (--running_ == 0) done_.notify_one();
        }
    }

    // The current loop: written under mutex_ before generation_ moves, read by workers after.
    Call call_ = nullptr;
    const void* context_ = nullptr;
    std::size_t count_ = 0;
    std::atomic<std::size_t> next_{0};
    std::exception_ptr error_;
    int running_ = 0;  // workers not yet done with the current loop
    std::uint64_t generation_ = 0;
    bool stop_ = false;
    std::atomic<bool> busy_{false};

    std::mutex mutex_;
    std::condition_variable wake_, done_;
    std::vector<std::thread> workers_;
};

/// A loop run once, as ThreadPool::for_chunks on threads started for it (none when one is enough).
template <class Body>
void parallel_for(std::size_t count, int threads, const Body& body) {
    const int workers = int(std::min<std::size_t>(std::size_t(resolve_threads(threads)), std::max<std::size_t>(count, 1)));
    if (workers <= 1) return body(std::size_t(0), count);
    ThreadPool(workers).for_chunks(count, body);
}

}  // namespace loopfield::detail
