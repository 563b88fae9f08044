// How each loop option changes the loop's measures: every option alone and the chosen default,
// against the simple loop, the crossfade and the paper's loop, on one input. Prints both lists of
// DESIGN's measures per loop and each bake's time over the paper loop's, measured in the same run.
//
//   build/bench/loops/loopfield_loops_bench                       # stationary turbulence, 50 x 50 x 100, 109 frames
//   build/bench/loops/loopfield_loops_bench --input loopfield-demo/input.npy --voxel-size 0.02
//       --flowline "x,y,z x,y,z ..." --block-size B               # the demo plume (its flow line from metrics.json)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/metrics.hpp"
#include "synthetic_fields.hpp"

using namespace loopfield;

namespace {

struct Args {
    std::string input;  // .npy; empty: stationary turbulence
    double voxel_size = 1.0;
    glm::ivec3 dims{50, 50, 100};
    int frames = 109;
    int loop = 60;
    int blocks = 50;
    int block_size = 16;
    std::string flowline;  // world coordinates; empty: up the centre along z
    std::string only;      // run only the rows whose name contains this
};

FlowLine parse_line(const std::string& text) {
    FlowLine line;
    std::istringstream points(text);
    for (std::string p; points >> p;) {
        glm::dvec3 v;
        if (std::sscanf(p.c_str(), "%lf,%lf,%lf", &v.x, &v.y, &v.z) != 3) throw Error("--flowline: bad point " + p);
        line.points.push_back(v);
    }
    return line;
}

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
        else if (k == "--block-size") a.block_size = std::stoi(value());
        else if (k == "--flowline") a.flowline = value();
        else if (k == "--only") a.only = value();
        else throw Error("unknown option " + k);
    }
    return a;
}

// `defaults` with the loop, blocks and flow line of `base`.
BakeOptions with_loop(BakeOptions defaults, const BakeOptions& base) {
    defaults.schedule.loop = base.schedule.loop;
    defaults.blocks = base.blocks;
    defaults.block_size = base.block_size;
    defaults.flowline = base.flowline;
    return defaults;
}

struct Variant {
    const char* name;
    std::function<void(BakeOptions&)> apply;
};

}  // namespace

int main(int argc, char** argv) try {
    const Args a = parse(argc, argv);
    Sequence input;
    if (a.input.empty()) {
        synthetic::StationaryTurbulence source(Grid{a.dims, {0, 0, 0}, a.voxel_size}, a.frames);
        input.grid = source.grid();
        for (int f = 0; f < a.frames; ++f) input.frames.push_back(*source.load(f));
        std::printf("input: stationary turbulence, %d x %d x %d voxels, %d frames\n", a.dims.x, a.dims.y, a.dims.z,
                    a.frames);
    } else {
        input = io::read_npy(a.input, Grid{{1, 1, 1}, {0, 0, 0}, a.voxel_size});
        std::printf("input: %s, %s, %d frames\n", a.input.c_str(), describe(input.grid).c_str(), input.frame_count());
    }
    SequenceSource source(input);
    const Grid& g = input.grid;
    const int available = input.frame_count();
    BakeOptions base = BakeOptions::paper();
    base.schedule.loop = a.loop;
    base.blocks = a.blocks;
    base.block_size = a.block_size;
    if (a.flowline.empty()) {
        const glm::dvec3 lo = g.bounds_min(), hi = g.bounds_max(), c = 0.5 * (lo + hi);
        base.flowline.points = {{c.x, c.y, lo.z + 0.5 * g.voxel_size}, {c.x, c.y, hi.z - 0.5 * g.voxel_size}};
    } else {
        base.flowline = parse_line(a.flowline);
    }

    // The paper's loop is the base; each row changes it as named. "default" is BakeOptions{}.
    const std::vector<Variant> variants = {
        {"simple", [](BakeOptions& o) { o.schedule.kind = ScheduleKind::simple; }},
        {"crossfade B=K/2", [](BakeOptions& o) { o.schedule.kind = ScheduleKind::crossfade; }},
        {"paper (average, nearest)", [](BakeOptions&) {}},
        {"overlap smooth", [](BakeOptions& o) { o.overlap = Overlap::smooth; }},
        {"fill blend", [](BakeOptions& o) { o.fill = Fill::blend; }},
        {"smooth + blend", [](BakeOptions& o) { o.overlap = Overlap::smooth; o.fill = Fill::blend; }},
        {"seam blend 2K/3, step fit", [](BakeOptions& o) {
             o.schedule.seam_blend = ScheduleOptions::default_seam_blend; o.schedule.step = ScheduleOptions::fit_step; }},
        {"  + keep variance", [](BakeOptions& o) {
             o.schedule.seam_blend = ScheduleOptions::default_seam_blend; o.schedule.step = ScheduleOptions::fit_step;
             o.keep_variance = true; }},
        {"smooth+blend, seam blend 16", [](BakeOptions& o) {
             o.overlap = Overlap::smooth; o.fill = Fill::blend; o.schedule.seam_blend = 16;
             o.schedule.step = ScheduleOptions::fit_step; }},
        {"  + keep variance", [](BakeOptions& o) {
             o.overlap = Overlap::smooth; o.fill = Fill::blend; o.schedule.seam_blend = 16;
             o.schedule.step = ScheduleOptions::fit_step; o.keep_variance = true; }},
        {"project", [](BakeOptions& o) { o.project = true; }},
        {"default", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); }},
        {"default + project", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); o.project = true; }},
        {"default + phase flow", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); o.phase = Phase::flow; }},
        {"default + start auto", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); o.search.start = true; }},
        {"default + K auto in [K-10, K]", [](BakeOptions& o) {
             o = with_loop(BakeOptions{}, o); o.search = {true, o.schedule.loop - 10, o.schedule.loop}; }},
        {"default + placement adaptive", [](BakeOptions& o) {
             o = with_loop(BakeOptions{}, o); o.placement = Placement::adaptive; }},
        {"paper + phase flow, step fit", [](BakeOptions& o) { o.phase = Phase::flow; o.schedule.step = ScheduleOptions::fit_step; }},
        {"paper + placement adaptive", [](BakeOptions& o) { o.placement = Placement::adaptive; }},
        {"paper + start auto", [](BakeOptions& o) { o.search.start = true; }},
    };

    struct Row {
        std::string name;
        LoopMetrics m;
        double seconds;
    };
    std::vector<Row> rows;
    double paper_seconds = 0.0;
    {
        const int used = BakePlan(g, base, available).required_frames();
        const std::vector<const Frame*> window = frame_pointers(input, 0, used);
        rows.push_back({"input", measure_loop(g, window, window, false), 0.0});
    }
    for (const Variant& v : variants) {
        if (!a.only.empty() && std::string(v.name).find(a.only) == std::string::npos &&
            std::string(v.name).find("paper") == std::string::npos)
            continue;
        BakeOptions o = base;
        v.apply(o);
        const auto t0 = std::chrono::steady_clock::now();  // the choices made from the input count as bake time
        Choice chosen;
        const BakePlan plan = plan_bake(source, o, {}, &chosen);
        std::istringstream choices(chosen.summary());
        for (std::string line; std::getline(choices, line);) std::printf("%-30s chose %s\n", v.name, line.c_str());
        if (plan.required_frames() > available) {
            std::printf("%-30s needs %d frames, the input has %d: skipped\n", v.name, plan.required_frames(), available);
            continue;
        }
        const Sequence looped = bake_sequence(source, plan);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (std::string(v.name).rfind("paper", 0) == 0) paper_seconds = seconds;
        const int start = plan.schedule().options().start;  // measured against the frames the bake read
        rows.push_back({v.name,
                        measure_loop(g, frame_pointers(looped), frame_pointers(input, start, plan.required_frames() - start)),
                        seconds});
    }
    std::printf("\n%-30s %7s %7s %7s %7s %7s | %7s %7s %7s %7s\n", "loop", "seam", "step", "detail", "high-k", "diverg",
                "seam", "peak", "fluct", "bake");
    std::printf("%-30s %7s %7s %7s %7s %7s | %7s %7s %7s %7s\n", "", "excess", "prom", "", "", "", "ratio", "ratio",
                "kept", "/paper");
    for (const Row& r : rows)
        std::printf("%-30s %7.3f %7.3f %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f %7.2f\n", r.name.c_str(), r.m.seam_excess,
                    r.m.step_prominence, r.m.detail, r.m.high_k, r.m.divergence_ratio, r.m.seam_ratio,
                    r.m.voxel_peak_ratio, r.m.fluctuation_retention, paper_seconds > 0 ? r.seconds / paper_seconds : 0.0);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "loopfield_loops_bench: %s\n", e.what());
    return 1;
}
