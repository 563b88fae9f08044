// loopfield — deterministic parallel loops over z-slices on a persistent pool of std::threads.
// Private to the projection module.
//
// Work is split by slice; each slice is processed by exactly one thread and reductions are computed
// per slice and summed in slice order, so results never depend on the number of threads. The pool
// stays alive across calls because a solve makes hundreds of short loops (one per smoothing sweep),
// where starting threads each time would cost more than the work.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace loopfield::detail {

class SliceExecutor {
public:
    /// threads = 0: all hardware threads; 1 runs everything on the calling thread.
    explicit SliceExecutor(int threads);
    ~SliceExecutor();
    SliceExecutor(const SliceExecutor&) = delete;
    SliceExecutor& operator=(const SliceExecutor&) = delete;

    int threads() const { return int(workers_.size()) + 1; }

    /// Calls f(k) for every k in [0, n); f must write only data owned by slice k and must not throw.
    /// `cells` is the loop's total work in cells: small loops run on the calling thread, where
    /// waking the pool would cost more than it saves (the results are the same either way).
    template <class F>
    void for_each(int n, std::size_t cells, F&& f) {
        if (n <= 0) return;
        if (workers_.empty() || n == 1 || cells < kSerialCells) {
            for (int k = 0; k < n; ++k) f(k);
            return;
        }
        using Body = std::remove_reference_t<F>;
        run(n, [](void* context, int k) { (*static_cast<Body*>(context))(k); },
            const_cast<void*>(static_cast<const void*>(&f)));
    }

    /// Sum over k of f(k), each term computed in parallel, added in k order.
    template <class F>
    double sum(int n, std::size_t cells, F&& f) {
        partial_.assign(std::size_t(n > 0 ? n : 0), 0.0);
        for_each(n, cells, [&](int k) { partial_[std::size_t(k)] = f(k); });
        double s = 0.0;
        for (double v : partial_) s += v;
        return s;
    }

private:
    static constexpr std::size_t kSerialCells = 4096;
    using Call = void (*)(void* context, int k);

    // Each thread's share of a loop: a contiguous range of slices. A thread works through its own
    // share first, so the same slices tend to stay on the same core from one loop to the next (their
    // data stays in its cache), then takes slices left in the others' shares, so a thread that is
    // late or preempted holds the loop up by at most the one slice it is on. `next` packs the loop's
    // generation (high 32 bits) and the share's slices not yet claimed (low 32 bits); a claim takes
    // the first of them and succeeds only while the generation is current, so a late thread never
    // touches the next loop.
    struct alignas(64) Share {
        std::atomic<std::uint64_t> next{0};
    };

    void run(int n, Call call, void* context);
    void work(std::uint32_t generation, int share);
    int claim(std::uint32_t generation, int share);
    int share_end(int share) const;  // one past the share's last slice
    void worker_loop(int share);

    // The current loop: written before its generation is published, read only after a claim.
    Call call_ = nullptr;
    void* context_ = nullptr;
    int count_ = 0;
    std::atomic<std::uint32_t> generation_{0};
    std::atomic<int> finished_{0};  // slices done
    std::unique_ptr<Share[]> shares_;

    std::mutex mutex_;
    std::condition_variable wake_;
    std::atomic<bool> stop_{false};
    std::vector<std::thread> workers_;
    std::vector<double> partial_;
};

}  // namespace loopfield::detail
