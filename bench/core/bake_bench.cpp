// The dense bake against a memcpy of the same output bytes, on the paper's case (50 x 50 x 100,
// K = 60, n = 50, 109 frames of stationary turbulence): the paper's loop and the default loop,
// on one thread and on all. What each loop does to the field is bench/loops.
//
//   build/bench/core/loopfield_bake_bench [--threads N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>

#include "loopfield/bake.hpp"
#include "synthetic_fields.hpp"

using namespace loopfield;

namespace {

template <class F>
double best_seconds(int repeats, const F& f) {
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
}

}  // namespace

int main(int argc, char** argv) try {
    int threads = 0;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--threads") threads = std::stoi(argv[i + 1]);
    const int K = 60, n = 50, frames = n + K - 1;
    const Grid grid{{50, 50, 100}, {0, 0, 0}, 1.0};
    synthetic::StationaryTurbulence turbulence(grid, frames);
    Sequence in;
    in.grid = grid;
    for (int f = 0; f < frames; ++f) in.frames.push_back(*turbulence.load(f));
    SequenceSource source(in);

    const std::size_t frame_bytes = grid.voxel_count() * sizeof(glm::vec3);
    std::vector<char> dst(frame_bytes);
    const double t_memcpy = best_seconds(5, [&] {
        for (int t = 0; t < K; ++t) std::memcpy(dst.data(), in.frames[std::size_t(t)].data(), frame_bytes);
    });
    const unsigned all = threads > 0 ? unsigned(threads) : std::max(1u, std::thread::hardware_concurrency());
    std::printf("paper's case: %s, K = %d, n = %d, %zu MB of output\n", describe(grid).c_str(), K, n,
                std::size_t(K) * frame_bytes >> 20);
    std::printf("  %-36s %8.1f ms   1.00x (baseline)\n", "memcpy of the output bytes", t_memcpy * 1e3);

    double checksum = 0;
    for (const auto& [name, defaults] : {std::pair<const char*, BakeOptions>{"paper's loop", BakeOptions::paper()},
                                         std::pair<const char*, BakeOptions>{"default loop", BakeOptions{}}}) {
        BakeOptions o = defaults;
        o.schedule.loop = K;
        o.blocks = n;
        o.block_size = 16;
        o.flowline.points = {{25, 25, 0.5}, {25, 25, 99.5}};
        for (unsigned t : {1u, all}) {
            o.threads = int(t);
            const double t_plan = best_seconds(3, [&] { BakePlan p(grid, o, frames); });
            const BakePlan plan(grid, o, frames);
            const double t_bake = best_seconds(3, [&] {
                bake(source, plan, [&](int, const Frame& f) { checksum += f[f.size() / 2].x; });
            });
            char label[64];
            std::snprintf(label, sizeof label, "%s, %u thread%s", name, t, t == 1 ? "" : "s");
            std::printf("  %-36s %8.1f ms   %.2fx memcpy (plan %.2fx)\n", label, t_bake * 1e3, t_bake / t_memcpy,
                        t_plan / t_memcpy);
            if (all == 1) break;
        }
    }
    std::printf("(checksum %g)\n", checksum);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "loopfield_bake_bench: %s\n", e.what());
    return 1;
}
