// `loopfield bake INPUT --out OUTPUT ...`.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "input.hpp"
#include "interrupt.hpp"
#include "loopfield/bake.hpp"
#include "loopfield/channels.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/coverage.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/gltf.hpp"
#include "loopfield/io/npy.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif
#include "loopfield/pipeline.hpp"
#include "option_checks.hpp"
#include "plan_report.hpp"

namespace loopfield::cli {
namespace {

// "x,y,z x,y,z ..." in world coordinates.
FlowLine parse_flowline(const std::string& text) {
    FlowLine line;
    line.points = parse_points_option("--flowline", text);
    return line;
}

// "fit" or a number >= 0.
double parse_step(const std::string& text) {
    if (text == "fit") return ScheduleOptions::fit_step;
    std::size_t used = 0;
    double step = -1.0;
    try {
        step = std::stod(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || !(step >= 0.0))
        throw Error("--step: '" + text + "' is not 'fit' or a number >= 0");
    return step;
}

// A whole number >= `least`, for `option`.
int parse_count(const std::string& option, const std::string& text, int least) {
    std::size_t used = 0;
    long value = -1;
    try {
        value = std::stol(text, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != text.size() || value < least || value > 1000000)
        throw Error(option + ": '" + text + "' is not a whole number >= " + std::to_string(least));
    return int(value);
}

// --start: a frame, or auto (searched).
void parse_start(const std::string& text, BakeOptions& o) {
    if (text == "auto") o.search.start = true;
    else o.schedule.start = parse_count("--start", text, 0);
}

// --loop: K, or auto:MIN:MAX (K searched in that range).
void parse_loop(const std::string& text, BakeOptions& o) {
    if (text.rfind("auto:", 0) != 0) {
        o.schedule.loop = parse_count("--loop", text, 2);
        return;
    }
    const std::size_t colon = text.find(':', 5);
    if (colon == std::string::npos) throw Error("--loop: '" + text + "' is not K or auto:MIN:MAX");
    o.search.loop_min = parse_count("--loop", text.substr(5, colon - 5), 2);
    o.search.loop_max = parse_count("--loop", text.substr(colon + 1), o.search.loop_min);
    o.schedule.loop = o.search.loop_min;
}

struct BakeArgs {
    InputOptions input;
    std::vector<std::string> outs;
    std::string channels;
    std::string schedule = "staggered";
    std::string overlap = to_string(BakeOptions{}.overlap);
    std::string fill = to_string(BakeOptions{}.fill);
    std::string step = "fit";
    std::string start = "0";
    std::string loop = std::to_string(ScheduleOptions{}.loop);
    std::string phase = to_string(BakeOptions{}.phase);
    std::string placement = to_string(BakeOptions{}.placement);
    std::string project_faces;
    std::string flowline;
    std::string flowline_file;
    std::string flowline_node;
    std::string codec;
    double tolerance = 0.0;
    bool dry_run = false;
    bool json = false;
    const CLI::Option* tolerance_option = nullptr;  // tells a given --tolerance from none
    const CLI::Option* block_size_option = nullptr;
    const CLI::Option* blend_option = nullptr;
    const CLI::Option* seam_blend_option = nullptr;
    const CLI::App* command = nullptr;  // tells the options given from the defaults
    BakeOptions options;

    bool tolerance_given() const { return tolerance_option && tolerance_option->count() > 0; }
};

// --codec and --tolerance: a codec alone uses its default bound, a bound alone the best lossy
// codec, neither the documented default (EncodeOptions: pred at 0.5 %).
EncodeOptions encode_options(const BakeArgs& a) {
    EncodeOptions e;
    if (!a.codec.empty()) e.codec = parse_codec(a.codec);
    else if (a.tolerance_given()) e.codec = best_lossy_codec;
    if (a.tolerance_given() && !codec_is_lossy(e.codec))
        throw UsageError("bake: --tolerance applies to lossy codecs, not --codec " + a.codec + " (exact or half)");
    if (a.tolerance_given()) e.tolerance = a.tolerance;
    e.threads = a.options.threads;
    try {  // every field comes from the command line
        e.validate();
    } catch (const Error& refused) {
        throw UsageError(std::string("bake: ") + refused.what());
    }
    return e;
}

// A crossfade or seam blend longer than every loop the command line allows (K, or the longest K
// of auto:MIN:MAX) cannot be baked whatever the input.
void check_blends_fit_the_loop(const BakeArgs& a, const BakeOptions& o) {
    const bool searched = o.search.loop_max > 0;
    const int longest_loop = searched ? o.search.loop_max : o.schedule.loop;
    auto check = [&](const CLI::Option* option, int frames, ScheduleKind kind) {
        if (option->count() > 0 && o.schedule.kind == kind && frames > longest_loop)
            throw UsageError("bake: " + option->get_name() + " " + std::to_string(frames) +
                             " is longer than the loop (K " + (searched ? "at most " : "= ") +
                             std::to_string(longest_loop) + ")");
    };
    check(a.blend_option, o.schedule.blend, ScheduleKind::crossfade);
    check(a.seam_blend_option, o.schedule.seam_blend, ScheduleKind::staggered);
}

// An option of one schedule given with another is the command line's mistake, not silently ignored.
void check_options_apply_to_the_schedule(const BakeArgs& a, ScheduleKind kind) {
    static const char* const staggered_only[] = {"--blocks", "--block-size", "--step",  "--seam-blend",
                                                 "--overlap", "--fill",      "--phase", "--placement",
                                                 "--keep-variance"};
    auto refuse = [&](const char* option, const char* schedules) {
        if (a.command->count(option) > 0)
            throw UsageError("bake: " + std::string(option) + " applies to " + schedules + ", not --schedule " +
                             a.schedule);
    };
    if (kind != ScheduleKind::staggered)
        for (const char* option : staggered_only) refuse(option, "the staggered schedule");
    if (kind != ScheduleKind::crossfade) refuse("--blend", "the crossfade schedule");
}

// The options' words and numbers; a value that names nothing is the command line's error.
BakeOptions parse_options(const BakeArgs& a) {
    try {
        BakeOptions options = a.options;
        options.schedule.kind = parse_schedule_kind(a.schedule);
        options.overlap = parse_overlap(a.overlap);
        options.fill = parse_fill(a.fill);
        options.schedule.step = parse_step(a.step);
        options.phase = parse_phase(a.phase);
        options.placement = parse_placement(a.placement);
        parse_start(a.start, options);
        parse_loop(a.loop, options);
        if (a.command->count("--project-faces") > 0) {
            if (!options.project) throw UsageError("bake: --project-faces applies with --project");
            options.projection.faces = face_flows_from_string(a.project_faces);
        }
        return options;
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {
        throw UsageError(e.what());
    }
}

// Where the bake writes: each --out by its form, at most one of each.
struct Outputs {
    std::string asset;     // .lfld
    std::string npy;       // .npy, dense frames
    std::string vdb;       // a directory (DIR/, or a name without extension): the looped VDB sequence
    std::vector<std::string> channels;  // --channels, written into the VDB sequence

    bool empty() const { return asset.empty() && npy.empty() && vdb.empty(); }
    std::string first() const { return !asset.empty() ? asset : !npy.empty() ? npy : vdb; }
};

std::vector<std::string> split_channels(const std::string& text) {
    std::vector<std::string> names;
    std::istringstream in(text);
    for (std::string name; std::getline(in, name, ',');) {
        if (name.empty()) throw UsageError("bake: --channels '" + text + "' has an empty name");
        names.push_back(name);
    }
    return names;
}

Outputs parse_outputs(const BakeArgs& a) {
    Outputs o;
    for (const std::string& out : a.outs) {
        if (out.empty()) throw UsageError("bake: --out is empty; give a path ending in .lfld, .npy or /");
        const std::string ext = io::lower_extension(out);
        const bool directory = out.back() == '/' || ext.empty();
        std::string& slot = ext == "lfld" ? o.asset : ext == "npy" ? o.npy : directory ? o.vdb : o.asset;
        if (!directory && ext != "lfld" && ext != "npy")
            throw UsageError("bake: --out " + out + " must end in .lfld (compressed asset), .npy (dense frames) or / "
                             "(a directory for the looped VDB sequence)");
        if (!slot.empty()) throw UsageError("bake: --out " + slot + " and --out " + out + " are the same kind of output");
        slot = out;
    }
#ifndef LOOPFIELD_HAVE_OPENVDB
    if (!o.vdb.empty()) throw UsageError("bake: this loopfield was built without OpenVDB; --out " + o.vdb + " is not available");
#endif
    if (!a.channels.empty()) {
        o.channels = split_channels(a.channels);
        if (o.vdb.empty())
            throw UsageError("bake: --channels are written into a looped VDB sequence: add --out DIR/");
    }
    return o;
}

void run_bake(const BakeArgs& a) {
    const Outputs outputs = parse_outputs(a);
    if (outputs.empty() && !a.dry_run) throw UsageError("bake: --out is required (or --dry-run to see the plan)");
    if (a.json && !a.dry_run) throw UsageError("bake: --json applies to --dry-run");
    BakeOptions options = parse_options(a);
    check_options_apply_to_the_schedule(a, options.schedule.kind);
    check_blends_fit_the_loop(a, options);
    if (options.schedule.kind != ScheduleKind::staggered && (!a.flowline.empty() || !a.flowline_file.empty()))
        throw UsageError("bake: --flowline and --flowline-file apply to the staggered schedule, not --schedule " +
                         a.schedule);
    if (!a.flowline_node.empty() && a.flowline_file.empty())
        throw UsageError("bake: --flowline-node applies to --flowline-file");
    if (options.schedule.kind == ScheduleKind::staggered) {
        if (!a.flowline.empty() && !a.flowline_file.empty())
            throw UsageError("bake: give --flowline or --flowline-file, not both");
        if (a.flowline.empty() && a.flowline_file.empty())
            throw UsageError("bake: the staggered schedule needs --flowline \"x,y,z x,y,z ...\", --flowline auto or "
                             "--flowline-file FILE.gltf");
        if (a.flowline != "auto")
            options.flowline = a.flowline_file.empty() ? parse_flowline(a.flowline)
                                                       : io::read_gltf_flowline(a.flowline_file, a.flowline_node);
    }
    const bool to_asset = !outputs.asset.empty() || (outputs.empty() && (!a.codec.empty() || a.tolerance_given()));
    if (!to_asset && (!a.codec.empty() || a.tolerance_given()))
        throw UsageError("bake: --codec and --tolerance apply to .lfld output, not " + outputs.first());
    const EncodeOptions encode = to_asset ? encode_options(a) : EncodeOptions{};
    const InterruptScope interrupt;  // Ctrl-C: the bake stops at its next frame and writes nothing
    // Read on demand: the bake holds only the input frames the current output frame reads.
    io::OpenedInput opened = open_input(a.input);
    const std::unique_ptr<FrameSource>& source = opened.source;
    const std::vector<std::unique_ptr<ScalarSource>> channels = io::open_channels(opened, a.input.path, outputs.channels);
    if (options.schedule.kind == ScheduleKind::staggered && a.flowline == "auto") {
        options.auto_flowline = true;
        if (a.block_size_option->count() == 0) options.block_size = 0;  // picked to cover the flow
    }
    // With --json, stdout holds the JSON alone.
    auto say = [&a](const char* tag, const std::string& line) {
        if (!a.json) std::printf("%-7s %s\n", tag, line.c_str());
    };
    say("input", a.input.path + ": " + std::to_string(source->frame_count()) + " frames, " + describe(source->grid()));
    Choice chosen;
    auto analysis = std::make_unique<Progress>("analyse");
    const BakeControl analyse{[&](int done, int total) { analysis->update(done, total); }, InterruptScope::flag()};
    const BakePlan plan = plan_bake(*source, options, analyse, &chosen);
    analysis.reset();
    std::vector<std::string> choices;
    std::istringstream choice_lines(chosen.summary());
    for (std::string line; std::getline(choice_lines, line);) {
        say("chose", line);
        choices.push_back(line);
    }
    say("plan", plan.summary());
    if (source->frame_count() < plan.required_frames()) {
        if (a.dry_run)
            throw Error("bake --dry-run: the plan needs " + std::to_string(plan.required_frames()) +
                        " input frames (start " + std::to_string(plan.schedule().options().start) + " + span " +
                        std::to_string(plan.schedule().span()) + "), " + a.input.path + " has " +
                        std::to_string(source->frame_count()));
    } else {
        // What the blocks cover, and the warnings every front end gives (bake() then refuses a short input).
        auto reading = std::make_unique<Progress>("coverage");
        const BakeControl coverage_control{[&](int done, int total) { reading->update(done, total); }, InterruptScope::flag()};
        const BakeCoverage coverage = measure_coverage(*source, plan, {}, coverage_control);
        reading.reset();
        if (plan.schedule().options().kind == ScheduleKind::staggered && !a.dry_run) say("cover", describe(coverage));
        for (const std::string& w : coverage.warnings) std::fprintf(stderr, "loopfield: warning: %s\n", w.c_str());
        if (a.dry_run) {
            DryRun d;
            d.input_path = a.input.path;
            d.input_frames = source->frame_count();
            d.out_path = outputs.first();
            d.encode = to_asset ? &encode : nullptr;
            d.choices = choices;
            d.plan = &plan;
            d.coverage = coverage;
            d.memory = estimate_bake_memory(plan, to_asset ? encode.frames_per_group : 0, int(channels.size()));
            std::vector<ScalarSource*> timed_channels;
            for (const auto& c : channels) timed_channels.push_back(c.get());
            d.time = estimate_bake_time(*source, plan, d.memory, d.encode, timed_channels);
            if (a.json) std::printf("%s\n", dry_run_json(d).dump(2).c_str());
            else print_dry_run(d);
            return;
        }
    }

    auto progress = std::make_unique<Progress>("bake");
    const BakeControl control{[&](int done, int total) { progress->update(done, total); }, InterruptScope::flag()};
    std::vector<ScalarSource*> scalars;
    for (const auto& c : channels) scalars.push_back(c.get());
#ifdef LOOPFIELD_HAVE_OPENVDB
    std::optional<io::VdbSequenceWriter> vdb;
    if (!outputs.vdb.empty()) {
        io::VdbWriteOptions o;
        o.fps = source->fps();
        o.loop_length = plan.frame_count();
        vdb.emplace(outputs.vdb, source->grid(), o);
    }
#endif
    // One bake feeds every output, each output frame straight into its file: memory is the bake's,
    // not K frames. Files appear only once the whole loop is made.
    std::shared_ptr<const Field> field;
    const auto bake_to = [&](const FrameSink& dense) {
        const ChannelSink sink = [&](int t, const Frame& frame, const std::vector<const ScalarFrame*>& values) {
#ifdef LOOPFIELD_HAVE_OPENVDB
            if (vdb) vdb->add(t, frame, outputs.channels, values);
#endif
            if (dense) dense(t, frame);
        };
        if (to_asset) field = bake_field(*source, scalars, plan, encode, control, a.input.path, sink);
        else bake(*source, scalars, plan, sink, control);
    };
    if (!outputs.npy.empty())
        io::write_npy_frames(outputs.npy, source->grid(), plan.frame_count(),
                             [&](const std::function<void(const Frame&)>& add) { bake_to([&](int, const Frame& f) { add(f); }); });
    else
        bake_to({});
    progress.reset();
    if (field) {
        field->save(outputs.asset);
        std::printf("wrote   %s: %d frames, codec %s, %.1fx smaller than float32, max error %.3g%% of the top speed\n",
                    outputs.asset.c_str(), field->frame_count(), codec_name(field->codec()), field->compression_ratio(),
                    100.0 * field->max_rel_error());
    }
    if (!outputs.npy.empty()) std::printf("wrote   %s (%d frames)\n", outputs.npy.c_str(), plan.frame_count());
#ifdef LOOPFIELD_HAVE_OPENVDB
    if (vdb) {
        const std::vector<std::string> files = vdb->commit();
        std::string grids = "vel";
        for (const std::string& c : outputs.channels) grids += ", " + c;
        std::printf("wrote   %zu files %s .. %s (grids %s)\n", files.size(), files.front().c_str(), files.back().c_str(),
                    grids.c_str());
    }
#endif
}

void add_bake_command(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    CLI::App* cmd = app.add_subcommand("bake", "Bake a seamlessly looping field from input frames");
    args->command = cmd;
    cmd->footer("Examples:\n"
                "  loopfield bake cache/ --flowline auto --loop 60 --dry-run\n"
                "  loopfield bake frames.npy --voxel-size 0.1 --out loop.lfld --loop 60 --blocks 50 --block-size 16 \\\n"
                "      --flowline \"2.5,2.5,0.5 2.5,2.5,9.5\"\n"
                "Warns (stderr) when the blocks cover less than 50 % of the flow's kinetic energy or more than a "
                "quarter of them sit at the grid's edge.");
    add_input_options(*cmd, args->input);
    cmd->add_option("--out", args->outs,
                    "Output: .lfld (compressed asset), .npy (dense frames) or DIR/ (the looped VDB sequence, "
                    "DIR/loop.0000.vdb ...); repeat it to write several from one bake; required unless --dry-run");
    cmd->add_option("--channels", args->channels,
                    "Scalar grids of a VDB cache to loop with the velocity into the VDB sequence, e.g. "
                    "density,temperature,flame");
    cmd->add_flag("--dry-run", args->dry_run,
                  "Print the plan (frames, blocks and their coverage, memory, a measured time estimate) and write nothing");
    cmd->add_flag("--json", args->json, "With --dry-run: print the plan as one JSON object (docs/cli.md)");
    add_quiet_flag(*cmd);
    cmd->add_option("--codec", args->codec, "Asset codec (default pred)")->check(codec_name_check());
    args->tolerance_option = cmd->add_option("--tolerance", args->tolerance,
                                             "Largest error, relative to the top speed, of a lossy codec (default 0.005)")
                                 ->check(number_between(0.0, 1.0));
    ScheduleOptions& s = args->options.schedule;
    cmd->add_option("--loop", args->loop,
                    "Loop length K in frames, or auto:MIN:MAX: the K in that range whose blocks' frames match "
                    "best across the loop")
        ->capture_default_str();
    cmd->add_option("--start", args->start,
                    "First input frame used, or auto: the start whose blocks' frames match best across the loop")
        ->capture_default_str();
    cmd->add_option("--phase", args->phase,
                    "Blocks' loop instants: linear (one step per block) | flow (the flow's travel time along the line)")
        ->capture_default_str();
    cmd->add_option("--placement", args->placement,
                    "Blocks along the line: uniform | adaptive (denser where the loop's frames differ most)")
        ->capture_default_str();
    cmd->add_option("--schedule", args->schedule, "simple | crossfade | staggered")->capture_default_str();
    args->blend_option =
        cmd->add_option("--blend", s.blend, "Crossfade length B in frames (default K/2)")->check(whole_number_at_least(1));
    cmd->add_option("--step", args->step,
                    "Staggered phase step per block, or fit: the largest step <= 1 whose frames the input has")
        ->capture_default_str();
    args->seam_blend_option = cmd->add_option("--seam-blend", s.seam_blend,
                                              "Frames over which each voxel passes from frame f to f - K at its own "
                                              "loop instant (0: a jump; default 2K/3)")
                                  ->check(whole_number_at_least(0));
    cmd->add_option("--overlap", args->overlap,
                    "Where blocks overlap: average (the paper) | smooth (each voxel's own smooth phase)")
        ->capture_default_str();
    cmd->add_flag("--keep-variance,!--no-keep-variance", args->options.keep_variance,
                  "Blends keep the fluctuation's energy (scaled about the voxel's temporal mean)")
        ->capture_default_str();
    cmd->add_option("--blocks", args->options.blocks, "Number of blocks n along the flow line")
        ->check(whole_number_at_least(1))
        ->capture_default_str();
    args->block_size_option = cmd->add_option("--block-size", args->options.block_size,
                                              "Block side b in voxels (with --flowline auto: picked to cover the flow)")
                                  ->check(whole_number_at_least(1))
                                  ->capture_default_str();
    cmd->add_flag("--project,!--no-project", args->options.project,
                  "Make each looped frame divergence-free (pressure projection; each face keeps its flux)")
        ->capture_default_str();
    cmd->add_option("--project-faces", args->project_faces,
                    "With --project, each face: keep (its flux) | open (the correction may change it) | closed "
                    "(a wall), one for all or six for -x,+x,-y,+y,-z,+z")
        ->default_str(describe(FaceFlows{}));
    cmd->add_option("--fill", args->fill, "Voxels no block covers: zero | simple | nearest | blend")->capture_default_str();
    cmd->add_option("--flowline", args->flowline,
                    "Flow line, world coordinates: \"x,y,z x,y,z ...\", or auto: up the centre of the flow's kinetic "
                    "energy, layer by layer along z");
    cmd->add_option("--flowline-file", args->flowline_file, "Flow line from a glTF line (.gltf or .glb)");
    cmd->add_option("--flowline-node", args->flowline_node, "The glTF node or mesh to take the line from");
    add_threads_option(*cmd, args->options.threads);
    cmd->callback([args] { run_bake(*args); });
}

const CommandRegistrar bake_registrar{"bake", add_bake_command};

}  // namespace
}  // namespace loopfield::cli
