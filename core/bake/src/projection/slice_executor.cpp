#include "slice_executor.hpp"

#include <chrono>

#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#endif

#include "parallel.hpp"

namespace loopfield::detail {

namespace {

// How long an idle worker keeps polling for the next loop before it sleeps: a solve's loops follow
// each other within microseconds, while between solves the pool must not take CPU from other work.
constexpr std::chrono::microseconds kSpin{200};
// How many busy-wait steps the calling thread takes for the last chunks of a loop before it yields.
constexpr int kWaitSpins = 1024;

// A busy-wait step that keeps the thread on its core: yielding would hand the core to another
// process for a whole time slice, far longer than the wait.
inline void cpu_relax() {
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
    _mm_pause();
#elif defined(__aarch64__)
    asm volatile("yield");
#endif
}

}  // namespace

SliceExecutor::SliceExecutor(int threads) {
    const int total = resolve_threads(threads);
    shares_ = std::make_unique<Share[]>(std::size_t(total));
    workers_.reserve(std::size_t(total - 1));
    for (int w = 1; w < total; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

SliceExecutor::~SliceExecutor() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_.store(true);
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
}

void SliceExecutor::run(int n, Call call, void* context) {
    call_ = call;
    context_ = context;
    count_ = n;
    finished_.store(0, std::memory_order_relaxed);
    const std::uint32_t generation = generation_.load(std::memory_order_relaxed) + 1;
    for (int s = 0; s < threads(); ++s) {
        const int size = share_end(s) - (s > 0 ? share_end(s - 1) : 0);
        shares_[std::size_t(s)].next.store((std::uint64_t(generation) << 32) | std::uint32_t(size),
                                           std::memory_order_relaxed);
    }
    {
        // Published under the mutex, so a worker about to sleep either sees it or is woken.
        std::lock_guard<std::mutex> lock(mutex_);
        generation_.store(generation, std::memory_order_release);
    }
    wake_.notify_all();
    work(generation, 0);
    // The slices still running are at most one per worker: a short wait, unless a worker was
    // preempted, and then yielding lets it finish.
    for (int spins = 0; finished_.load(std::memory_order_acquire) < n; ++spins) {
        if (spins < kWaitSpins) cpu_relax();
        else std::this_thread::yield();
    }
}

int SliceExecutor::claim(std::uint32_t generation, int share) {
    std::atomic<std::uint64_t>& next = shares_[std::size_t(share)].next;
    std::uint64_t v = next.load(std::memory_order_acquire);
    for (;;) {
        if (std::uint32_t(v >> 32) != generation || std::uint32_t(v) == 0) return -1;
        if (next.compare_exchange_weak(v, v - 1, std::memory_order_acq_rel, std::memory_order_acquire))
            return share_end(share) - int(std::uint32_t(v));
    }
}

int SliceExecutor::share_end(int share) const {
    return int(std::int64_t(count_) * (share + 1) / threads());
}

void SliceExecutor::work(std::uint32_t generation, int share) {
    const int shares = threads();
    for (int d = 0; d < shares; ++d)
        for (int k; (k = claim(generation, (share + d) % shares)) >= 0;) {
            call_(context_, k);
            finished_.fetch_add(1, std::memory_order_release);
        }
}

void SliceExecutor::worker_loop(int share) {
    using Clock = std::chrono::steady_clock;
    const auto generation = [this] { return generation_.load(std::memory_order_acquire); };
    std::uint32_t seen = generation();
    for (;;) {
        const Clock::time_point until = Clock::now() + kSpin;
        for (unsigned spins = 0; generation() == seen && !stop_.load(std::memory_order_acquire); ++spins) {
            if (spins % 64 == 63 && Clock::now() > until) {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_.load() || generation() != seen; });
                break;
            }
            cpu_relax();
        }
        if (stop_.load(std::memory_order_acquire)) return;
        seen = generation();
        work(seen, share);
    }
}

}  // namespace loopfield::detail
