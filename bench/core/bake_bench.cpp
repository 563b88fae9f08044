// The bake against a memcpy of the same output bytes, on the paper's case (50 x 50 x 100,
// K = 60, n = 50), and the metrics table of the three schedules on a synthetic field.
//
//   build/bench/core/loopfield_bake_bench [--threads N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <thread>

#include "loopfield/bake.hpp"
#include "loopfield/metrics.hpp"

using namespace loopfield;

namespace {

// A divergence-free, non-periodic turbulent field: the curl of a stream function made of
// travelling Fourier modes with incommensurate frequencies, plus a steady updraft.
Sequence synthetic_field(glm::ivec3 dims, int frames, std::uint32_t seed) {
    struct Mode {
        glm::dvec3 k, a;
        double omega, phase;
    };
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Mode> modes(24);
    for (Mode& m : modes) {
        m.k = glm::dvec3(u(rng), u(rng), u(rng)) * 0.35;
        m.a = glm::dvec3(u(rng), u(rng), u(rng)) / (1.0 + 4.0 * (m.k.x * m.k.x + m.k.y * m.k.y + m.k.z * m.k.z));
        m.omega = 0.05 + 0.25 * std::abs(u(rng)) * std::sqrt(2.0);
        m.phase = 3.14159 * u(rng);
    }
    Sequence s;
    s.grid.dims = dims;
    for (int f = 0; f < frames; ++f) {
        Frame frame(s.grid.voxel_count());
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) {
                    glm::dvec3 v(0.0, 0.0, 0.5);
                    for (const Mode& m : modes) {
                        // psi = a cos(k.x - omega t + phase); curl psi = -sin(...) (k x a)
                        const double arg = m.k.x * x + m.k.y * y + m.k.z * z - m.omega * f + m.phase;
                        v += -std::sin(arg) * glm::dvec3(m.k.y * m.a.z - m.k.z * m.a.y, m.k.z * m.a.x - m.k.x * m.a.z,
                                                         m.k.x * m.a.y - m.k.y * m.a.x) * 10.0;
                    }
                    frame[s.grid.index(x, y, z)] = glm::vec3(v);
                }
        s.frames.push_back(std::move(frame));
    }
    return s;
}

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

int main(int argc, char** argv) {
    int threads = 0;
    for (int i = 1; i + 1 < argc; ++i)
        if (std::string(argv[i]) == "--threads") threads = std::stoi(argv[i + 1]);
    const int K = 60, n = 50;
    const glm::ivec3 dims(50, 50, 100);
    std::printf("making a synthetic %d x %d x %d field, %d frames...\n", dims.x, dims.y, dims.z, n + K - 1);
    const Sequence in = synthetic_field(dims, n + K - 1, 7);

    BakeOptions o;
    o.schedule.loop = K;
    o.blocks = n;
    o.block_size = 16;
    o.flowline.points = {{25, 25, 0.5}, {25, 25, 99.5}};
    o.threads = threads;
    const BakePlan plan(in.grid, o);
    std::printf("plan: %s\n\n", plan.summary().c_str());

    // Baseline: memcpy of the bake's output bytes (K frames), measured in the same run.
    const std::size_t frame_bytes = in.grid.voxel_count() * sizeof(glm::vec3);
    std::vector<char> dst(frame_bytes);
    const double t_memcpy = best_seconds(5, [&] {
        for (int t = 0; t < K; ++t) std::memcpy(dst.data(), in.frames[std::size_t(t)].data(), frame_bytes);
    });
    SequenceSource source(in);
    double checksum = 0;
    auto run_bake = [&](const BakePlan& p) {
        bake(source, p, [&](int, const Frame& f) { checksum += f[f.size() / 2].x; });
    };
    const double t_bake = best_seconds(3, [&] { run_bake(plan); });
    BakeOptions one = o;
    one.threads = 1;
    const BakePlan plan1(in.grid, one);
    const double t_bake1 = best_seconds(3, [&] { run_bake(plan1); });
    const double t_plan = best_seconds(3, [&] { BakePlan p(in.grid, o); });
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    std::printf("paper's case, %zu MB of output\n", std::size_t(K) * frame_bytes >> 20);
    std::printf("  memcpy of the output bytes    %8.1f ms   1.00x (baseline)\n", t_memcpy * 1e3);
    std::printf("  bake, 1 thread                %8.1f ms   %.2fx memcpy\n", t_bake1 * 1e3, t_bake1 / t_memcpy);
    std::printf("  bake, %u threads               %8.1f ms   %.2fx memcpy\n", threads ? threads : hw, t_bake * 1e3,
                t_bake / t_memcpy);
    std::printf("  plan (blocks, cover groups)   %8.1f ms   %.2fx memcpy\n\n", t_plan * 1e3, t_plan / t_memcpy);

    std::printf("metrics on the synthetic field (K = %d, n = %d, b = 16)\n", K, n);
    std::printf("%-12s %8s %8s %8s %8s %8s %8s\n", "", "seam", "peak", "energy", "fluct", "fluct", "diverg");
    const auto print = [](const char* name, const LoopMetrics& m) {
        std::printf("%-12s %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f\n", name, m.seam_ratio, m.voxel_peak_ratio,
                    m.energy_retention, m.fluctuation_retention, m.fluctuation_retention_worst, m.divergence_ratio);
    };
    const auto all = frame_pointers(in);
    print("input", measure_loop(in.grid, all, all, false));
    for (ScheduleKind kind : {ScheduleKind::simple, ScheduleKind::crossfade, ScheduleKind::staggered}) {
        BakeOptions ko = o;
        ko.schedule.kind = kind;
        const Sequence looped = bake_sequence(in, ko);
        const BakePlan kp(in.grid, ko);
        print(to_string(kind), measure_loop(in.grid, frame_pointers(looped), frame_pointers(in, 0, kp.required_frames())));
    }
    std::printf("(checksum %g)\n", checksum);
    return 0;
}
