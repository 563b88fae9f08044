// Deterministic parallel loops over z-slices: work is split by slice, reductions are computed per slice
// and summed in slice order, so results never depend on the number of threads.
#pragma once

#include <algorithm>
#include <memory>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace loopfield {
namespace plume {
namespace detail {

class SliceExecutor {
public:
    /// threads = 0: all hardware threads.
    explicit SliceExecutor(int threads)
        : arena_(std::make_unique<tbb::task_arena>(threads > 0 ? threads : int(tbb::task_arena::automatic))) {}

    /// Calls f(k) for every k in [0, n), in parallel; f must write only data owned by k.
    template <class F>
    void for_each(int n, F&& f) const {
        arena_->execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, n), [&](const tbb::blocked_range<int>& r) {
                for (int k = r.begin(); k != r.end(); ++k) f(k);
            });
        });
    }

    /// Sum over k of f(k), each term computed in parallel, added in k order.
    template <class F>
    double sum(int n, F&& f) const {
        std::vector<double> part(std::size_t(std::max(n, 0)));
        for_each(n, [&](int k) { part[std::size_t(k)] = f(k); });
        double s = 0.0;
        for (double v : part) s += v;
        return s;
    }

    /// Maximum over k of f(k) (order-independent, so trivially deterministic).
    template <class F>
    double max(int n, F&& f) const {
        std::vector<double> part(std::size_t(std::max(n, 0)));
        for_each(n, [&](int k) { part[std::size_t(k)] = f(k); });
        double m = 0.0;
        for (double v : part) m = std::max(m, v);
        return m;
    }

private:
    std::unique_ptr<tbb::task_arena> arena_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
