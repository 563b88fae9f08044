// `loopfield preview LOOP.lfld --out DIR [--input INPUT]`: the pictures of a baked loop.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "flame_options.hpp"
#include "flame_pictures.hpp"
#include "input.hpp"
#include "loopfield/encoder.hpp"
#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/provenance.hpp"
#include "open_asset.hpp"
#include "option_checks.hpp"
#include "loopfield/metrics.hpp"
#include "preview.hpp"

namespace loopfield::cli {
namespace {

struct PreviewArgs {
    std::string asset;
    std::string out;
    InputOptions input;  // --input and the options describing it
    std::string axis = "y";
    PreviewOptions options;
    FlameArgs flame;
};

// The loop to draw: an .lfld asset, or dense looped frames (read with the --input options that
// place them) held as a lossless asset in memory, so that every picture samples it the same way.
std::shared_ptr<const Field> open_loop(const PreviewArgs& a) {
    if (io::lower_extension(a.asset) == "lfld") return open_asset("preview", a.asset);
    InputOptions looped = a.input;
    looped.path = a.asset;
    const std::unique_ptr<FrameSource> frames = open_input(looped).source;
    EncodeOptions lossless;
    lossless.codec = Codec::raw;
    lossless.threads = a.options.threads;
    FieldEncoder encoder(frames->grid(), frames->frame_count(), frames->fps(), lossless);
    for (int k = 0; k < frames->frame_count(); ++k) encoder.add_frame(*frames->load(k));
    return encoder.finish();
}

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// The flame the loop drives, and with an input the flame the input drives from the bake's start.
void write_flames(const PreviewArgs& a, const std::shared_ptr<const Field>& field, const std::string& name,
                  FrameSource* input, int start, std::vector<PreviewFile>& files) {
    const int K = field->frame_count();
    FieldFrameSource loop(field, a.options.threads);
    FlameOptions options;
    try {
        options = resolve_flame(a.flame, loop, field->provenance_json(), a.options.axis, a.options.threads);
    } catch (const UsageError&) {
        throw;
    } catch (const Error& e) {
        // The other pictures stand without it: a still loop has no flow line to place the emitter on.
        std::printf("flame   none: %s (place it with --emitter and --emitter-radius)\n", e.what());
        return;
    }
    const FlameFilm film = film_flame(loop, true, options, K, a.flame.periods, name);
    auto path = [&](const std::string& file) { return (std::filesystem::path(a.out) / (a.options.prefix + file)).string(); };
    files.push_back(write_flame_gif(path("flame.gif"), film));
    files.push_back(write_flame_strip(path("flame-strip.png"), film));
    std::vector<std::pair<std::string, FlameMetrics>> rows;
    if (input && input->frame_count() - start < K + 3) {
        std::printf("flame   %s has %d frames from the bake's start %d; its flame needs K + 3 = %d (one period of "
                    "warm-up and 3 to measure): the loop's flame is measured against its own\n",
                    a.input.path.c_str(), input->frame_count() - start, start, K + 3);
        input = nullptr;
    }
    if (input) {
        FrameRange played(*input, start, input->frame_count() - start);
        const FlameFilm reference = film_flame(played, false, options, K, 1, "input");
        files.push_back(write_flame_comparison(path("flames.png"), {&film, &reference}));
        files.push_back(write_flame_jerk_plot(path("flame-jerk.png"), {&film, &reference}, {{31, 119, 180}, {90, 90, 90}}));
        rows = {{"input", measure_flame(reference.record, reference.record)}, {name, measure_flame(film.record, reference.record)}};
    } else {
        files.push_back(write_flame_jerk_plot(path("flame-jerk.png"), {&film}, {{31, 119, 180}}));
        rows = {{name + " (own median)", measure_flame(film.record, film.record)}};
    }
    std::printf("\n");
    print_flame_table(rows);
    std::printf("\n");
}

void run_preview(PreviewArgs a) {
    a.options.axis = a.axis == "x" ? 0 : a.axis == "y" ? 1 : 2;
    const std::shared_ptr<const Field> field = open_loop(a);
    std::error_code ec;
    std::filesystem::create_directories(a.out, ec);
    if (!std::filesystem::is_directory(a.out)) throw Error(a.out + ": cannot create the output directory");
    const int K = field->frame_count();
    std::printf("loop    %s: K = %d frames at %g fps, %s\n", a.asset.c_str(), K, field->fps(), describe(field->grid()).c_str());

    // The jump plot: the loop's steps, and the input's over the frames the bake read, when given.
    std::vector<PreviewFile> files;
    FieldFrameSource loop(field, a.options.threads);
    const std::vector<double> loop_steps = step_rms(loop, true);
    // The plot's legend holds about 14 characters.
    std::string name = std::filesystem::path(a.asset).filename().string();
    if (name.size() > 14) name = name.substr(0, 12) + "..";
    std::vector<JumpSeries> loops = {{name, loop_steps, {31, 119, 180}}};
    const std::string plot = (std::filesystem::path(a.out) / (a.options.prefix + "jumps.png")).string();
    std::unique_ptr<FrameSource> input;
    int start = 0;
    if (a.input.path.empty()) {
        files.push_back(write_jump_plot(plot, loops, nullptr, K, median(loop_steps), "the loop's median"));
    } else {
        input = open_input(a.input).source;
        if (input->grid().dims != field->grid().dims)
            throw Error("preview: " + a.input.path + " (" + describe(input->grid()) + ") has a different grid than " +
                        a.asset + " (" + describe(field->grid()) + ")");
        const Provenance p = parse_provenance(field->provenance_json(), a.asset);
        start = p.start;
        const int read_end = p.required_frames > p.start ? p.required_frames : p.start + K;
        const int available = input->frame_count() - start;
        if (available < 2)
            throw Error("preview: " + a.asset + " was baked from frame " + std::to_string(start) + " on; " +
                        a.input.path + " has " + std::to_string(input->frame_count()) + " frames");
        const int count = std::min(available, std::max(read_end - start, 2 * K + 1));
        FrameRange compared(*input, start, count);
        const std::vector<double> steps = step_rms(compared, false);
        // The unit: the input's median step over the frames the bake read, as metrics' seam ratio.
        const std::vector<double> read(steps.begin(), steps.begin() + std::min<std::ptrdiff_t>(
                                                                           std::ptrdiff_t(steps.size()), std::max(1, read_end - start - 1)));
        const JumpSeries in{start ? "input from " + std::to_string(start) : "input", steps, {90, 90, 90}};
        files.push_back(write_jump_plot(plot, loops, &in, K, median(read), "input median"));
    }
    for (PreviewFile& f : write_field_previews(field, a.out, a.options)) files.push_back(std::move(f));
    if (a.flame.enabled) write_flames(a, field, name, input.get(), start, files);
    std::printf("wrote\n");
    for (const PreviewFile& f : files) {
        if (f.frames > 1)
            std::printf("  %s  %d x %d, %d frames: %s\n", f.path.c_str(), f.width, f.height, f.frames, f.what.c_str());
        else
            std::printf("  %s  %d x %d: %s\n", f.path.c_str(), f.width, f.height, f.what.c_str());
    }
}

void add_preview_command(CLI::App& app) {
    auto args = std::make_shared<PreviewArgs>();
    CLI::App* cmd = app.add_subcommand("preview", "Draw a baked loop: jump plot, slice PNG, loop GIF, particle GIF");
    cmd->footer("Example:\n  loopfield preview loop.lfld --out previews --input frames.npy --axis y --particles 3000\n"
                "Writes jumps.png, slice.png, loop.gif (K frames: the slice over one loop, so the wrap shows as the GIF\n"
                "loops) and particles.gif (2K frames: particles advected through two loops) into --out.");
    cmd->add_option("ASSET", args->asset, "The baked loop: an .lfld asset, or looped frames (placed by the --input options)")->required();
    cmd->add_option("--out", args->out, "Output directory (created if missing)")->required();
    add_input_options(*cmd, args->input, "--input");
    cmd->add_option("--axis", args->axis, "The slice's normal, and the axis the particles are seen along: x, y or z")
        ->check(CLI::IsMember({"x", "y", "z"}))
        ->capture_default_str();
    cmd->add_option("--slice", args->options.slice, "The slice's voxel layer along --axis (default: the middle one)")
        ->check(whole_number_at_least(0));
    cmd->add_option("--times", args->options.times, "slice.png: panels at t = 0, K/N, 2K/N, ...")
        ->check(whole_number_at_least(1))
        ->capture_default_str();
    cmd->add_option("--particles", args->options.particles, "particles.gif: particles advected (0: no particle GIF)")
        ->check(whole_number_at_least(0))
        ->capture_default_str();
    cmd->add_option("--scale", args->options.scale, "Pixels per voxel (default: the long side about 256 pixels)")
        ->check(CLI::Range(1, 64));
    cmd->add_option("--seed", args->options.seed, "Particle seeds' random seed")->capture_default_str();
    add_threads_option(*cmd, args->options.threads, "Decoding threads");
    add_flame_options(*cmd, args->flame, true);
    add_quiet_flag(*cmd);
    cmd->callback([args] { run_preview(*args); });
}

const CommandRegistrar preview_registrar{"preview", add_preview_command};

}  // namespace
}  // namespace loopfield::cli
