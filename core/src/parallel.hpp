// loopfield — split [0, count) into contiguous chunks over threads. Private to core.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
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

}  // namespace loopfield::detail
