// How each loop option changes the loop's measures: every option alone and the chosen default,
// against the simple loop, the crossfade and the paper's loop, on one input or on every field of
// the stationary family (tests/field/stationary_fields.hpp), then the worst and best figure of each
// row over the family. Prints both lists of DESIGN's measures per loop, the divergence off the
// grid's faces and in its outermost layer of voxels, and each bake's time over the paper loop's,
// measured in the same run.
//
//   build/bench/loops/loopfield_loops_bench                       # kolmogorov turbulence, 50 x 50 x 100, 109 frames
//   build/bench/loops/loopfield_loops_bench --field "wind tunnel" # another member of the family
//   build/bench/loops/loopfield_loops_bench --family              # every member, then each row's worst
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
#include "loopfield/io/file_source.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/metrics.hpp"
#include "plume_field.hpp"

using namespace loopfield;

namespace {

struct Args {
    std::string input;  // .npy; empty: a member of the stationary family
    std::string field = "kolmogorov";
    bool family = false;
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
        else if (k == "--field") a.field = value();
        else if (k == "--family") a.family = true;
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

constexpr const char* kPaper = "paper (average, nearest)";  // the row bake times are over

struct Variant {
    const char* name;
    std::function<void(BakeOptions&)> apply;
};

struct Row {
    std::string name;
    LoopMetrics m;
    double seconds;
};

// The rows of one input: its own, then each variant's bake, measured against the frames it read.
std::vector<Row> measure_variants(const Args& a, const Sequence& input, const FlowLine& line) {
    SequenceSource source(input);
    const Grid& g = input.grid;
    const int available = input.frame_count();
    BakeOptions base = BakeOptions::paper();
    base.schedule.loop = a.loop;
    base.blocks = a.blocks;
    base.block_size = a.block_size;
    base.flowline = line;

    // The paper's loop is the base; each row changes it as named. "default" is BakeOptions{}.
    const std::vector<Variant> variants = {
        {"simple", [](BakeOptions& o) { o.schedule.kind = ScheduleKind::simple; }},
        {"crossfade B=K/2", [](BakeOptions& o) { o.schedule.kind = ScheduleKind::crossfade; }},
        {kPaper, [](BakeOptions&) {}},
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
        {"default, step 0 (no stagger)", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); o.schedule.step = 0.0; }},
        {"default + project", [](BakeOptions& o) { o = with_loop(BakeOptions{}, o); o.project = true; }},
        {"default + project open", [](BakeOptions& o) {
             o = with_loop(BakeOptions{}, o); o.project = true; o.projection.faces = FaceFlows::all(FaceFlow::open); }},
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

    std::vector<Row> rows;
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
        for (std::string text; std::getline(choices, text);) std::printf("%-30s chose %s\n", v.name, text.c_str());
        if (plan.required_frames() > available) {
            std::printf("%-30s needs %d frames, the input has %d: skipped\n", v.name, plan.required_frames(), available);
            continue;
        }
        const Sequence looped = bake_sequence(source, plan);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const int start = plan.schedule().options().start;  // measured against the frames the bake read
        rows.push_back({v.name,
                        measure_loop(g, frame_pointers(looped), frame_pointers(input, start, plan.required_frames() - start)),
                        seconds});
    }
    return rows;
}

void print_rows(const std::vector<Row>& rows) {
    double paper_seconds = 0.0;
    for (const Row& r : rows)
        if (r.name == kPaper) paper_seconds = r.seconds;
    std::printf("\n%-30s %7s %7s %7s %7s %7s %7s %7s | %7s %7s %7s %7s\n", "loop", "seam", "step", "detail", "high-k",
                "diverg", "div", "div", "seam", "peak", "fluct", "bake");
    std::printf("%-30s %7s %7s %7s %7s %7s %7s %7s | %7s %7s %7s %7s\n", "", "excess", "prom", "", "", "", "inside",
                "faces", "ratio", "ratio", "kept", "/paper");
    for (const Row& r : rows)
        std::printf("%-30s %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f | %7.3f %7.3f %7.3f %7.2f\n", r.name.c_str(),
                    r.m.seam_excess, r.m.step_prominence, r.m.detail, r.m.high_k, r.m.divergence_ratio,
                    r.m.divergence_interior_ratio, r.m.divergence_faces_ratio, r.m.seam_ratio, r.m.voxel_peak_ratio,
                    r.m.fluctuation_retention, paper_seconds > 0 ? r.seconds / paper_seconds : 0.0);
}

// Per row, over the family: the largest seam excess, step prominence and divergence (all, inside,
// at the faces) with the field it came from, and the range of detail and high-k.
void print_family_extremes(const std::vector<std::string>& fields, const std::vector<std::vector<Row>>& rows) {
    std::printf("\nworst over the family (%zu fields: the largest, and where); detail and high-k: lowest..highest\n",
                fields.size());
    std::printf("%-30s %-20s %-20s %-20s %-20s %-20s %-13s %-13s\n", "loop", "seam excess", "step prom", "divergence",
                "div inside", "div faces", "detail", "high-k");
    for (std::size_t r = 0; r < rows[0].size(); ++r) {
        auto worst = [&](double LoopMetrics::*m) {
            std::size_t at = 0;
            for (std::size_t f = 0; f < rows.size(); ++f)
                if (rows[f][r].m.*m > rows[at][r].m.*m) at = f;
            char text[64];
            std::snprintf(text, sizeof text, "%.3f %s", rows[at][r].m.*m, fields[at].c_str());
            return std::string(text);
        };
        auto range = [&](double LoopMetrics::*m) {
            double lo = rows[0][r].m.*m, hi = lo;
            for (const std::vector<Row>& field : rows) lo = std::min(lo, field[r].m.*m), hi = std::max(hi, field[r].m.*m);
            char text[32];
            std::snprintf(text, sizeof text, "%.3f..%.3f", lo, hi);
            return std::string(text);
        };
        std::printf("%-30s %-20s %-20s %-20s %-20s %-20s %-13s %-13s\n", rows[0][r].name.c_str(),
                    worst(&LoopMetrics::seam_excess).c_str(), worst(&LoopMetrics::step_prominence).c_str(),
                    worst(&LoopMetrics::divergence_ratio).c_str(), worst(&LoopMetrics::divergence_interior_ratio).c_str(),
                    worst(&LoopMetrics::divergence_faces_ratio).c_str(), range(&LoopMetrics::detail).c_str(),
                    range(&LoopMetrics::high_k).c_str());
    }
}

}  // namespace

int main(int argc, char** argv) try {
    const Args a = parse(argc, argv);
    if (!a.input.empty()) {
        const Sequence input = io::read_npy(a.input, Grid{{1, 1, 1}, {0, 0, 0}, a.voxel_size});
        std::printf("input: %s, %s, %d frames\n", a.input.c_str(), describe(input.grid).c_str(), input.frame_count());
        const FlowLine line = a.flowline.empty() ? stationary::centre_line(input.grid, 2) : parse_line(a.flowline);
        print_rows(measure_variants(a, input, line));
        return 0;
    }
    const Grid grid{a.dims, {0, 0, 0}, a.voxel_size};
    std::vector<std::string> names;
    std::vector<std::vector<Row>> rows;
    for (const stationary::Field& field : stationary::family_with_plume()) {
        if (!a.family && field.name != a.field) continue;
        std::unique_ptr<FrameSource> source = field.make(grid, a.frames);
        const Sequence input = io::read_all(*source);
        std::printf("\ninput: %s (%s), %s, %d frames\n", field.name.c_str(), field.what.c_str(),
                    describe(input.grid).c_str(), input.frame_count());
        const FlowLine line = a.flowline.empty() ? field.flowline(input.grid) : parse_line(a.flowline);
        rows.push_back(measure_variants(a, input, line));
        names.push_back(field.name);
        print_rows(rows.back());
        std::fflush(stdout);
    }
    if (rows.empty()) throw Error("--field: the family has no field called '" + a.field + "'");
    if (rows.size() > 1) print_family_extremes(names, rows);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "loopfield_loops_bench: %s\n", e.what());
    return 1;
}
