// `loopfield demo`: simulate a plume, loop it four ways, show which loop is seamless.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flame_options.hpp"
#include "flame_pictures.hpp"
#include "loopfield/atomic_file.hpp"
#include "loopfield/bake.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/field.hpp"
#include "loopfield/metrics.hpp"
#include "loopfield/pipeline.hpp"
#include "loopfield/plume.hpp"
#include "metrics_table.hpp"
#include "option_checks.hpp"
#include "preview.hpp"

namespace loopfield::cli {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct DemoArgs {
    std::string out = "loopfield-demo";
    std::vector<int> size{50, 50, 100};
    int frames = 200;
    std::uint64_t seed = 1;
    int loop = 60;
    int blocks = 50;
    int threads = 0;
    bool no_cache = false;
    int particles = 2000;
    FlameArgs flame;
};

// The flame's emitter in the demo: the plume's own source, a disc on the floor centred horizontally.
FlameArgs with_plume_source(FlameArgs f, const DemoArgs& a) {
    plume::PlumeParams p;
    p.dims = {a.size[0], a.size[1], a.size[2]};
    const double width = std::min(p.dims.x, p.dims.y) * p.voxel_size, height = p.dims.z * p.voxel_size;
    if (f.emitter.empty()) {
        const double source_height = std::max(p.source_height * height, p.voxel_size);
        f.emitter = std::to_string(0.5 * p.dims.x * p.voxel_size) + "," + std::to_string(0.5 * p.dims.y * p.voxel_size) +
                    "," + std::to_string(0.5 * source_height);
        if (f.height <= 0.0) f.height = source_height;
    }
    if (f.radius <= 0.0) f.radius = p.source_radius * width;
    return f;
}

// The demo's input window: the quasi-stationary frames a staggered loop reads, with the simulation's
// parameters. Cached in the output directory as input.npy, keyed by the parameters and the loop's
// span, and read from there a frame at a time.
struct DemoInput {
    std::unique_ptr<io::NpyFrameSource> frames;  // the window, frames [start, start + span) of the run
    int start = 0;                               // its first frame in the run
    int quasi_stationary = 0;
};

DemoInput simulate_or_reuse(const DemoArgs& a, int span) {
    plume::PlumeParams params;
    params.dims = {a.size[0], a.size[1], a.size[2]};
    params.frames = a.frames;
    params.seed = a.seed;
    params.threads = a.threads;
    plume::validate(params);
    if (span > a.frames)
        throw Error("demo: the loops need " + std::to_string(span) + " frames, the run has " + std::to_string(a.frames) +
                    "; raise --frames");
    const json key = {{"plume", json::parse(plume::to_json(params))}, {"span", span}};
    const fs::path cache_json = fs::path(a.out) / "input.json", cache_npy = fs::path(a.out) / "input.npy";
    Grid placement;  // the plume's: origin 0, its voxel size
    placement.voxel_size = params.voxel_size;
    auto open_window = [&] { return std::make_unique<io::NpyFrameSource>(cache_npy.string(), placement, params.fps); };

    if (!a.no_cache && fs::exists(cache_json) && fs::exists(cache_npy)) {
        std::ifstream in(cache_json);
        const json cached = json::parse(in, nullptr, false);
        if (!cached.is_discarded() && cached.value("key", json()) == key) {
            DemoInput d;
            d.frames = open_window();
            d.start = cached.at("start").get<int>();
            d.quasi_stationary = cached.at("quasi_stationary").get<int>();
            if (d.frames->frame_count() == span) {
                std::printf("simulate  reusing the cached run in %s (same parameters and seed %llu)\n",
                            cache_npy.string().c_str(), static_cast<unsigned long long>(a.seed));
                return d;
            }
        }
    }

    std::printf("simulate  plume %d x %d x %d voxels, %d frames, seed %llu\n", a.size[0], a.size[1], a.size[2],
                a.frames, static_cast<unsigned long long>(a.seed));
    // The run goes to disk frame by frame (memory: the solver and one frame); the window the loops
    // read is copied from it once the statistics say where the plume settles.
    const auto t0 = std::chrono::steady_clock::now();
    const fs::path run_npy = fs::path(a.out) / "simulation.npy";
    plume::Solver solver(params);
    std::vector<plume::FrameStats> stats;
    {
        Progress progress("simulate");
        io::write_npy_frames(run_npy.string(), solver.grid(), a.frames, [&](const std::function<void(const Frame&)>& add) {
            for (int f = 0; f < a.frames; ++f) {
                const plume::FrameStats& s = stats.emplace_back(solver.advance_frame());
                add(solver.velocity());
                char detail[96];
                std::snprintf(detail, sizeof detail, "mean speed %.3f, PCG %d it, residual %.1e", s.mean_speed,
                              s.pcg_iterations, s.pcg_residual);
                progress.update(f + 1, a.frames, detail);
            }
        });
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    DemoInput d;
    d.quasi_stationary = plume::quasi_stationary_start(stats);
    d.start = d.quasi_stationary;
    if (d.start + span > a.frames) {
        d.start = a.frames - span;
        std::printf("simulate  note: quasi-stationary from frame %d, but %d frames are needed; using frames %d-%d\n",
                    d.quasi_stationary, span, d.start, a.frames - 1);
    }
    // The cost per voxel and frame, to plan other sizes by.
    const double voxel_frames = double(a.size[0]) * a.size[1] * a.size[2] * a.frames;
    const double ns_per_voxel_frame = 1e9 * seconds / voxel_frames;
    std::printf("simulate  %.2f s per frame, %.0f ns per voxel and frame; quasi-stationary from frame %d (mean "
                "speed settles)\n",
                seconds / a.frames, ns_per_voxel_frame, d.quasi_stationary);
    {
        io::NpyFrameSource run(run_npy.string(), placement, params.fps);
        io::write_npy_frames(cache_npy.string(), run.grid(), span, [&](const std::function<void(const Frame&)>& add) {
            for (int f = d.start; f < d.start + span; ++f) add(*run.load(f));
        });
    }
    fs::remove(run_npy);
    d.frames = open_window();

    const json record = {{"key", key},
                         {"start", d.start},
                         {"quasi_stationary", d.quasi_stationary},
                         {"seconds_per_frame", seconds / a.frames},
                         {"ns_per_voxel_frame", ns_per_voxel_frame},
                         {"stats", json::parse(plume::to_json(stats))}};
    write_file_atomically(cache_json.string(), [&](std::ostream& out) { out << record.dump(1) << "\n"; });
    return d;
}

std::string flowline_text(const FlowLine& line) {
    std::ostringstream s;
    s.precision(4);
    for (std::size_t i = 0; i < line.points.size(); ++i)
        s << (i ? " " : "") << line.points[i].x << "," << line.points[i].y << "," << line.points[i].z;
    return s.str();
}


void run_demo(const DemoArgs& a) {
    if (a.size.size() != 3) throw Error("demo: --size takes nx,ny,nz");
    fs::create_directories(a.out);
    const int K = a.loop, n = a.blocks;
    if (K < 2) throw Error("demo: --loop is " + std::to_string(K) + ", must be at least 2");
    if (n < 1) throw Error("demo: --blocks is " + std::to_string(n) + ", must be at least 1");
    struct Loop {
        const char* name;
        BakeOptions options;
        std::array<unsigned char, 3> rgb;
    };
    auto with = [&](BakeOptions o, ScheduleKind kind) {
        o.schedule.kind = kind;
        o.schedule.loop = K;
        o.blocks = n;
        o.threads = a.threads;
        return o;
    };
    // The baselines, the paper's loop exactly, and the default bake.
    const std::vector<Loop> loops = {{"simple", with({}, ScheduleKind::simple), {214, 39, 40}},
                                     {"crossfade", with({}, ScheduleKind::crossfade), {255, 127, 14}},
                                     {"paper", with(BakeOptions::paper(), ScheduleKind::staggered), {148, 103, 189}},
                                     {"staggered", with({}, ScheduleKind::staggered), {31, 119, 180}}};
    // The input window holds what the hungriest loop reads: the paper's staircase of one frame per
    // block, or the default loop's K + seam blend (its staircase then fits into the same frames).
    int span = 0;
    for (const Loop& l : loops) span = std::max(span, minimum_input_frames(l.options));
    const DemoInput input = simulate_or_reuse(a, span);
    FrameSource& source = *input.frames;
    const Grid& grid = source.grid();

    const AutoFlowLine auto_line = pick_flowline(source, 0, source.frame_count(), n);
    std::printf("flowline  %s (plume centre per layer; blocks of %d voxels cover %.0f%% of its kinetic energy)\n",
                flowline_text(auto_line.line).c_str(), auto_line.block_size, 100.0 * auto_line.energy_covered);

    MetricsTable table;
    // The measures stream their frames again and again; at hero sizes they take a while.
    auto measure = [&](const std::string& label, FrameSource& loop, FrameSource& against, bool periodic) {
        Progress progress(label);
        return measure_loop(loop, against, periodic, a.threads,
                            [&](int done, int total) { progress.update(done, total); });
    };
    const LoopMetrics input_metrics = measure("measure input", source, source, false);
    table.add("input", input_metrics);
    json report = {{"grid", {grid.dims.x, grid.dims.y, grid.dims.z}},
                   {"loop", K},
                   {"blocks", n},
                   {"block_size", auto_line.block_size},
                   {"start", input.start},
                   {"flowline", flowline_text(auto_line.line)}};
    // Each loop in turn (memory: the bake's input frames, the encoder, and what the measures hold):
    // baked once, each frame written to the dense .npy and encoded into the compressed asset an engine
    // loads (the default codec) as it is made, then measured from the .npy against the input frames
    // its own bake read, and its per-frame jump RMS kept for the plot.
    std::vector<std::string> written = {(fs::path(a.out) / "input.npy").string()};
    EncodeOptions encode;
    encode.threads = a.threads;
    std::map<std::string, std::shared_ptr<const Field>> fields;
    std::vector<JumpSeries> jumps;
    // The flames: every loop's and the input's, from the plume's own source, seen along y.
    const FlameOptions flame =
        a.flame.enabled ? resolve_flame(with_plume_source(a.flame, a), source, {}, 1, a.threads) : FlameOptions{};
    std::vector<FlameFilm> films;
    films.reserve(loops.size() + 1);
    std::vector<std::string> asset_lines;
    for (const Loop& l : loops) {
        BakeOptions o = l.options;
        o.block_size = auto_line.block_size;
        o.flowline = auto_line.line;
        const BakePlan plan(grid, o, source.frame_count());
        std::printf("bake      %s\n", plan.summary().c_str());
        const fs::path base = fs::path(a.out) / l.name;
        std::shared_ptr<const Field> field;
        {
            Progress progress(l.name);
            io::write_npy_frames(base.string() + ".npy", grid, plan.frame_count(),
                                 [&](const std::function<void(const Frame&)>& add) {
                                     field = bake_field(source, plan, encode,
                                                        {[&](int done, int total) { progress.update(done, total); }, nullptr},
                                                        "loopfield demo plume, seed " + std::to_string(a.seed),
                                                        [&](int, const Frame& frame) { add(frame); });
                                 });
        }
        field->save(base.string() + ".lfld");

        io::NpyFrameSource looped(base.string() + ".npy", grid, source.fps());
        FrameRange used(source, 0, plan.required_frames());
        const LoopMetrics metrics = measure(std::string("measure ") + l.name, looped, used, true);
        table.add(l.name, metrics);
        report["loops"][l.name] = metrics_json(metrics);
        jumps.push_back({l.name, step_rms(looped, true), l.rgb});
        if (a.flame.enabled) films.push_back(film_flame(looped, true, flame, K, a.flame.periods, l.name));

        fields[l.name] = field;
        char line[160];
        std::snprintf(line, sizeof line, "asset     %-9s %s, %.1fx smaller than float32, max error %.2f%% of the top speed",
                      l.name, codec_name(field->codec()), field->compression_ratio(), 100.0 * field->max_rel_error());
        asset_lines.push_back(line);
        report["loops"][l.name]["asset_ratio"] = field->compression_ratio();
        written.push_back(base.string() + ".npy");
        written.push_back(base.string() + ".lfld");
    }
    if (a.flame.enabled) {
        FrameRange played(source, 0, source.frame_count());
        films.push_back(film_flame(played, false, flame, K, 1, "input"));
    }
    std::printf("\n");
    table.print();
    std::printf("\n");
    if (a.flame.enabled) {
        const FlameFilm& reference = films.back();
        std::vector<std::pair<std::string, FlameMetrics>> rows = {{"input", measure_flame(reference.record, reference.record)}};
        report["input_flame"] = flame_json(rows.front().second);
        for (std::size_t i = 0; i + 1 < films.size(); ++i) {
            rows.emplace_back(films[i].label, measure_flame(films[i].record, reference.record));
            report["loops"][films[i].label]["flame"] = flame_json(rows.back().second);
        }
        print_flame_table(rows);
        std::printf("\n");
    }
    for (const std::string& line : asset_lines) std::printf("%s\n", line.c_str());

    // The pictures: per-frame jump RMS over two periods, in units of the input's median step; the
    // staggered loop's slice, loop and particles (and the simple loop's, whose seam shows).
    const JumpSeries input_jumps{"input", step_rms(source, false), {90, 90, 90}};
    std::vector<PreviewFile> pictures = {write_jump_plot((fs::path(a.out) / "jumps.png").string(), jumps, &input_jumps,
                                                         K, input_metrics.input_step_rms_median, "input median")};
    PreviewOptions preview;
    preview.threads = a.threads;
    preview.particles = a.particles;
    for (PreviewFile& f : write_field_previews(fields.at("staggered"), a.out, preview)) pictures.push_back(std::move(f));
    preview.prefix = "simple-";
    preview.slice_png = false;
    preview.particles = 0;
    for (PreviewFile& f : write_field_previews(fields.at("simple"), a.out, preview)) pictures.push_back(std::move(f));
    if (a.flame.enabled) {
        auto film = [&](const std::string& name) -> const FlameFilm& {
            return *std::find_if(films.begin(), films.end(), [&](const FlameFilm& f) { return f.label == name; });
        };
        const fs::path dir(a.out);
        pictures.push_back(write_flame_gif((dir / "flame.gif").string(), film("staggered")));
        pictures.push_back(write_flame_strip((dir / "flame-strip.png").string(), film("staggered")));
        pictures.push_back(write_flame_gif((dir / "simple-flame.gif").string(), film("simple")));
        pictures.push_back(write_flame_strip((dir / "simple-flame-strip.png").string(), film("simple")));
        std::vector<const FlameFilm*> all;
        std::vector<Rgb> colours;
        for (const FlameFilm& f : films) all.push_back(&f);
        for (const Loop& l : loops) colours.push_back(l.rgb);
        colours.push_back({90, 90, 90});
        pictures.push_back(write_flame_comparison((dir / "flames.png").string(), all));
        pictures.push_back(write_flame_jerk_plot((dir / "flame-jerk.png").string(), all, colours));
    }
    for (const PreviewFile& f : pictures) written.push_back(f.path);

    const std::string metrics_path = (fs::path(a.out) / "metrics.json").string();
    write_file_atomically(metrics_path, [&](std::ostream& out) { out << report.dump(2) << "\n"; });
    written.push_back(metrics_path);

    std::printf("wrote\n");
    for (const std::string& p : written) std::printf("  %s\n", p.c_str());
    std::printf("\nbake your own frames (float32 .npy of shape (frames, nz, ny, nx, 3)) the same way:\n");
    std::printf("  loopfield bake frames.npy --out loop.npy --voxel-size %g --loop %d --blocks %d --block-size %d "
                "--flowline \"%s\"\n",
                grid.voxel_size, K, n, auto_line.block_size, flowline_text(auto_line.line).c_str());
}

void add_demo_command(CLI::App& app) {
    auto args = std::make_shared<DemoArgs>();
    CLI::App* cmd = app.add_subcommand("demo", "Simulate a smoke plume, loop it four ways, compare the loops");
    cmd->footer("Examples:\n  loopfield demo --out loopfield-demo\n"
                "  loopfield demo --out big-demo --size 96,96,192 --frames 180 --particles 4000");
    cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
    cmd->add_option("--size", args->size, "Plume grid nx,ny,nz")->delimiter(',')->expected(3)->capture_default_str();
    cmd->add_option("--frames", args->frames, "Frames to simulate")->capture_default_str();
    cmd->add_option("--seed", args->seed, "Simulation seed")->capture_default_str();
    cmd->add_option("--loop", args->loop, "Loop length K")->capture_default_str();
    cmd->add_option("--blocks", args->blocks, "Blocks n along the flow line")->capture_default_str();
    add_threads_option(*cmd, args->threads);
    cmd->add_flag("--no-cache", args->no_cache, "Simulate again even if a cached run matches");
    cmd->add_option("--particles", args->particles, "particles.gif: particles advected through the staggered loop")
        ->capture_default_str();
    add_flame_options(*cmd, args->flame, true);
    add_quiet_flag(*cmd);
    cmd->callback([args] { run_demo(*args); });
}

const CommandRegistrar demo_registrar{"demo", add_demo_command};

}  // namespace
}  // namespace loopfield::cli
