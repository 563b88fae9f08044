// The flame a loop drives, timed against the bake of the same loop in the same run, and measured:
// the simple loop's, the crossfade's, the default's and the default's without a staircase of
// phases (step 0) flames against the input's.
//
//   loopfield_flame_bench [--input frames.npy --voxel-size H] [--dims 50,50,100] [--frames 110]
//                         [--loop 60] [--blocks 50] [--periods 3] [--threads 1]
//
// Without --input, a stationary turbulent field (tests/field/synthetic_fields.hpp). The emitter is the
// default one (the flow line's first point, half a block side), the flow line auto.
#include <chrono>
#include <cstdio>
#include <string>

#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "loopfield/flame.hpp"
#include "loopfield/io/npy.hpp"
#include "synthetic_fields.hpp"

using namespace loopfield;

namespace {

struct Args {
    std::string input;
    double voxel_size = 0.02;
    glm::ivec3 dims{50, 50, 100};
    int frames = 110, loop = 60, blocks = 50, periods = 3, threads = 1;
};

Args parse(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        const std::string k = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(k + " needs a value");
            return argv[++i];
        };
        if (k == "--input") a.input = value();
        else if (k == "--voxel-size") a.voxel_size = std::stod(value());
        else if (k == "--dims") {
            if (std::sscanf(value().c_str(), "%d,%d,%d", &a.dims.x, &a.dims.y, &a.dims.z) != 3) throw Error("--dims x,y,z");
        } else if (k == "--frames") a.frames = std::stoi(value());
        else if (k == "--loop") a.loop = std::stoi(value());
        else if (k == "--blocks") a.blocks = std::stoi(value());
        else if (k == "--periods") a.periods = std::stoi(value());
        else if (k == "--threads") a.threads = std::stoi(value());
        else throw Error("unknown option " + k);
    }
    return a;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) try {
    const Args a = parse(argc, argv);
    Sequence input;
    if (a.input.empty()) {
        synthetic::StationaryTurbulence source(Grid{a.dims, {0, 0, 0}, a.voxel_size}, a.frames);
        input.grid = source.grid();
        for (int f = 0; f < a.frames; ++f) input.frames.push_back(*source.load(f));
        std::printf("input: stationary turbulence, %s, %d frames\n", describe(input.grid).c_str(), a.frames);
    } else {
        input = io::read_npy(a.input, Grid{{1, 1, 1}, {0, 0, 0}, a.voxel_size});
        std::printf("input: %s, %s, %d frames\n", a.input.c_str(), describe(input.grid).c_str(), input.frame_count());
    }
    SequenceSource source(input);
    const AutoFlowLine line = pick_flowline(source, 0, input.frame_count(), a.blocks);

    FlameOptions flame;
    flame.threads = a.threads;
    flame.emitter = default_flame_emitter(source);
    flame.substeps = flame_substeps(source, flame);
    const int K = a.loop;
    const FlameRecord reference = record_flame(source, false, flame, {K, input.frame_count() - K}, K);

    std::printf("\n%-10s %8s %8s %12s %8s %8s %8s %8s\n", "loop", "bake s", "flame s", "flame/bake", "jerk", "seam",
                "bright", "height");
    std::printf("%-10s %8s %8s %12s %8s %8s %8s %8s\n", "", "", "", "", "promin", "jerk", "drift", "drift");
    const FlameMetrics own = measure_flame(reference, reference);
    std::printf("%-10s %8s %8s %12s %8.3f %8s %8.3f %8.3f\n", "input", "", "", "", own.flame_jerk_prominence, "",
                own.flame_brightness_drift, own.flame_height_drift);
    struct Row {
        const char* name;
        ScheduleKind kind;
        double step;
    };
    for (const Row& row : {Row{"simple", ScheduleKind::simple, ScheduleOptions::fit_step},
                           Row{"crossfade", ScheduleKind::crossfade, ScheduleOptions::fit_step},
                           Row{"default", ScheduleKind::staggered, ScheduleOptions::fit_step},
                           Row{"step 0", ScheduleKind::staggered, 0.0}}) {
        BakeOptions o;
        o.schedule.kind = row.kind;
        o.schedule.step = row.step;
        o.schedule.loop = K;
        o.blocks = a.blocks;
        o.block_size = line.block_size;
        o.flowline = line.line;
        o.threads = a.threads;
        const BakePlan plan(input.grid, o, input.frame_count());
        auto t0 = std::chrono::steady_clock::now();
        Sequence looped = bake_sequence(source, plan);
        const double bake_s = seconds_since(t0);
        SequenceSource loop(looped);
        t0 = std::chrono::steady_clock::now();
        const FlameRecord r = record_flame(loop, true, flame, {K, a.periods * K}, K);
        const double flame_s = seconds_since(t0);
        const FlameMetrics m = measure_flame(r, reference);
        std::printf("%-10s %8.2f %8.2f %11.2fx %8.3f %8.3f %8.3f %8.3f\n", row.name, bake_s, flame_s, flame_s / bake_s,
                    m.flame_jerk_prominence, m.flame_seam_jerk, m.flame_brightness_drift, m.flame_height_drift);
    }
    std::printf("\nflame: one period of warm-up and %d recorded, advected and rendered (%d x %d x %d voxels, %d substeps a "
                "frame) on %d thread(s); bake: the same loop's dense bake on as many.\n",
                a.periods, input.grid.dims.x, input.grid.dims.y, input.grid.dims.z, flame.substeps, a.threads);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "loopfield_flame_bench: %s\n", e.what());
    return 1;
}
