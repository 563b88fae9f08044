// Plume simulator benchmark: time per frame at the paper's 50 x 50 x 100 for 200 frames, as ratios
// against baselines measured in the same run (one memcpy of a frame; one dense trilinear float32
// sampling pass over the grid, the unit of work of one semi-Lagrangian advection), plus the
// quasi-stationary start and per-frame mean speed and fluctuation energy.
//
//   bench_plume [--frames N] [--dims X Y Z] [--threads T] [--every K]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "loopfield/error.hpp"
#include "loopfield/plume.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Best of `repeats` timings of fn, seconds.
template <class F>
double best_time(int repeats, F&& fn) {
    double best = 1e30;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        fn();
        best = std::min(best, seconds_since(t0));
    }
    return best;
}

double memcpy_frame_seconds(std::size_t voxels) {
    std::vector<float> a(voxels * 3, 1.0f), b(voxels * 3, 0.0f);
    return best_time(20, [&] {
        std::memcpy(b.data(), a.data(), a.size() * sizeof(float));
        asm volatile("" : : "r"(b.data()) : "memory");
    });
}

/// One trilinear sample of a float32 grid per voxel, at each voxel displaced by a pseudo-random offset.
double sampling_pass_seconds(glm::ivec3 n) {
    const std::size_t count = std::size_t(n.x) * n.y * n.z;
    std::vector<float> field(count), out(count);
    for (std::size_t c = 0; c < count; ++c) field[c] = float((c * 2654435761u) % 1000) * 1e-3f;
    const auto at = [&](int i, int j, int k) { return field[std::size_t(i) + std::size_t(n.x) * (j + std::size_t(n.y) * k)]; };
    return best_time(5, [&] {
        std::size_t c = 0;
        for (int k = 0; k < n.z; ++k)
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i, ++c) {
                    const float x = std::min(std::max(i + 0.37f * float(c % 7) - 1.1f, 0.0f), float(n.x - 1.001f));
                    const float y = std::min(std::max(j + 0.29f * float(c % 5) - 0.6f, 0.0f), float(n.y - 1.001f));
                    const float z = std::min(std::max(k - 0.83f, 0.0f), float(n.z - 1.001f));
                    const int i0 = int(x), j0 = int(y), k0 = int(z);
                    const float fx = x - i0, fy = y - j0, fz = z - k0;
                    const float a = at(i0, j0, k0) + fx * (at(i0 + 1, j0, k0) - at(i0, j0, k0));
                    const float b = at(i0, j0 + 1, k0) + fx * (at(i0 + 1, j0 + 1, k0) - at(i0, j0 + 1, k0));
                    const float d = at(i0, j0, k0 + 1) + fx * (at(i0 + 1, j0, k0 + 1) - at(i0, j0, k0 + 1));
                    const float e = at(i0, j0 + 1, k0 + 1) + fx * (at(i0 + 1, j0 + 1, k0 + 1) - at(i0, j0 + 1, k0 + 1));
                    const float lo = a + fy * (b - a), hi = d + fy * (e - d);
                    out[c] = lo + fz * (hi - lo);
                }
        asm volatile("" : : "r"(out.data()) : "memory");
    });
}

int parse_int(int argc, char** argv, int& i) {
    if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_plume: %s needs a value\n", argv[i]);
        std::exit(2);
    }
    return std::atoi(argv[++i]);
}

}  // namespace

int main(int argc, char** argv) {
    loopfield::plume::PlumeParams params;
    int every = 10;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--frames") params.frames = parse_int(argc, argv, i);
        else if (arg == "--threads") params.threads = parse_int(argc, argv, i);
        else if (arg == "--every") every = std::max(1, parse_int(argc, argv, i));
        else if (arg == "--dims") {
            params.dims.x = parse_int(argc, argv, i);
            params.dims.y = parse_int(argc, argv, i);
            params.dims.z = parse_int(argc, argv, i);
        } else {
            std::fprintf(stderr, "usage: bench_plume [--frames N] [--dims X Y Z] [--threads T] [--every K]\n");
            return 2;
        }
    }
    try {
        loopfield::plume::validate(params);
    } catch (const loopfield::Error& e) {
        std::fprintf(stderr, "bench_plume: %s\n", e.what());
        return 2;
    }
    const std::size_t voxels = std::size_t(params.dims.x) * params.dims.y * params.dims.z;
    const double memcpy_s = memcpy_frame_seconds(voxels);
    const double sampling_s = sampling_pass_seconds(params.dims);

    std::printf("plume %d x %d x %d, %d frames at %.0f fps, seed %llu, threads %d (0 = all)\n", params.dims.x,
                params.dims.y, params.dims.z, params.frames, params.fps, (unsigned long long)params.seed,
                params.threads);
    std::printf("%6s %4s %5s %10s %10s %11s %9s %9s %5s %9s\n", "frame", "sub", "ms", "mean|u|", "max|u|",
                "fluct.E", "div_rel", "cdiv_rel", "pcg", "resid");
    auto last = Clock::now();
    const auto t0 = last;
    const std::clock_t cpu0 = std::clock();
    const auto result = loopfield::plume::simulate(params, [&](int done, int total, const loopfield::plume::FrameStats& s) {
        const double ms = seconds_since(last) * 1e3;
        last = Clock::now();
        if (done % every == 0 || done == 1 || done == total)
            std::printf("%6d %4d %5.0f %10.4f %10.4f %11.3e %9.2e %9.2e %5d %9.2e\n", s.frame, s.substeps, ms,
                        s.mean_speed, s.max_speed, s.fluctuation_energy, s.divergence_rel, s.centered_divergence_rel,
                        s.pcg_iterations, s.pcg_residual);
    });
    const double total_s = seconds_since(t0);
    const double cpu_s = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    const double per_frame = total_s / params.frames;

    const auto& stats = result.stats;
    const int start = loopfield::plume::quasi_stationary_start(stats);
    double mean_speed = 0, fluct = 0, iters = 0, substeps = 0, worst_div = 0, worst_cdiv = 0;
    for (const auto& s : stats) {
        iters += s.pcg_iterations;
        substeps += s.substeps;
        worst_div = std::max(worst_div, s.divergence_rel);
        worst_cdiv = std::max(worst_cdiv, s.centered_divergence_rel);
    }
    for (std::size_t f = std::size_t(start); f < stats.size(); ++f) {
        mean_speed += stats[f].mean_speed;
        fluct += stats[f].fluctuation_energy;
    }
    const double quasi = double(stats.size() - std::size_t(start));
    std::printf("\nquasi-stationary from frame %d (%d frames); there mean |u| %.4f m/s, fluctuation energy %.3e m^2/s^2\n",
                start, int(quasi), mean_speed / quasi, fluct / quasi);
    std::printf("substeps per frame %.2f, PCG iterations per frame (worst substep) %.1f, tolerance %.0e\n",
                substeps / stats.size(), iters / stats.size(), params.pcg_tolerance);
    std::printf("worst divergence after projection: MAC %.2e, voxel-centre central differences %.2e (of gradient RMS)\n",
                worst_div, worst_cdiv);
    std::printf("\nbaseline memcpy of one frame (%.1f MB): %.3f ms; dense float32 trilinear pass over the grid: %.3f ms\n",
                voxels * 12.0 / 1e6, memcpy_s * 1e3, sampling_s * 1e3);
    const double cpu_per_frame = cpu_s / params.frames;
    std::printf("time per frame %.1f ms wall = %.0f x memcpy = %.1f x sampling pass\n", per_frame * 1e3,
                per_frame / memcpy_s, per_frame / sampling_s);
    std::printf("CPU time per frame %.1f ms (all threads) = %.0f x memcpy = %.1f x sampling pass\n",
                cpu_per_frame * 1e3, cpu_per_frame / memcpy_s, cpu_per_frame / sampling_s);
    std::printf("total wall time for %d frames: %.1f s (target for 200 frames of 50x50x100: < 120 s); "
                "CPU time %.1f s over all threads (%.2f cores busy; below 2 means the machine was shared)\n",
                params.frames, total_s, cpu_s, cpu_s / total_s);
    return 0;
}
