// loopfield — parallel loops over [0, count) on short-lived threads. Private to core.
#pragma once

#include <algorithm>
#include <cstddef>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace loopfield::detail {

inline int resolve_threads(int requested) {
    if (requested > 0) return requested;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

/// Calls body(begin, end) on disjoint chunks covering [0, count). Each element is
/// processed by exactly one call, so per-element results do not depend on the
/// thread count. The first exception thrown by a chunk is rethrown.
template <class Body>
void parallel_for(std::size_t count, int threads, const Body& body) {
    const std::size_t workers = std::min<std::size_t>(std::size_t(resolve_threads(threads)), std::max<std::size_t>(count, 1));
    if (workers <= 1) {
        body(std::size_t(0), count);
        return;
    }
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> errors(workers);
    for (std::size_t w = 0; w < workers; ++w) {
        pool.emplace_back([&, w] {
            try {
                body(count * w / workers, count * (w + 1) / workers);
            } catch (...) {
                errors[w] = std::current_exception();
            }
        });
    }
    for (std::thread& t : pool) t.join();
    for (const std::exception_ptr& e : errors)
        if (e) std::rethrow_exception(e);
}

/// Calls body(i) for each i in [0, count), handing the next i to whichever of `threads` (at
/// least 1) is free: for items of uneven cost. After an exception no new item starts; the
/// first one is rethrown.
template <class Body>
void parallel_for_each(std::size_t count, int threads, const Body& body) {
    threads = int(std::min<std::size_t>(std::size_t(std::max(threads, 1)), count));
    if (threads <= 1) {
        for (std::size_t i = 0; i < count; ++i) body(i);
        return;
    }
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto work = [&] {
        for (std::size_t i; (i = next.fetch_add(1)) < count;) {
            try {
                body(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (!error) error = std::current_exception();
                next = count;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace loopfield::detail
