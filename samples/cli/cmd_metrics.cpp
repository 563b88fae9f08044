// `loopfield metrics LOOP --input INPUT`: both lists of loop measures, as a table or JSON.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "flame_options.hpp"
#include "input.hpp"
#include "loopfield/field.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/error.hpp"
#include "loopfield/metrics.hpp"
#include "metrics_table.hpp"
#include "option_checks.hpp"

namespace loopfield::cli {
namespace {

struct MetricsArgs {
    InputOptions looped;
    std::string input;
    int start = 0;
    int used = 0;
    int threads = 0;
    bool json = false;
    FlameArgs flame;
};

// The flames the loop and the used input drive, measured: the loop's against the input's, and the
// input's against itself. The emitter is the asset's flow line start unless given.
std::pair<FlameMetrics, FlameMetrics> measure_flames(const MetricsArgs& a, FrameSource& looped, FrameSource& used) {
    const std::string provenance =
        io::lower_extension(a.looped.path) == "lfld" ? Field::open(a.looped.path)->provenance_json() : std::string();
    const FlameOptions options = resolve_flame(a.flame, looped, provenance, 1, a.threads);
    const int K = looped.frame_count();
    if (used.frame_count() < K + 3)
        throw Error("metrics: --flame: the input's flame warms up for K = " + std::to_string(K) + " frames and needs 3 more; " +
                    "the input has " + std::to_string(used.frame_count()) + " from --start");
    const FlameRecord loop = record_flame(looped, true, options, {K, a.flame.periods * K}, K);
    const FlameRecord input = record_flame(used, false, options, {K, used.frame_count() - K}, K);
    return {measure_flame(loop, input), measure_flame(input, input)};
}

void run_metrics(const MetricsArgs& a) {
    // Both streamed, a few frames at a time: a loop and its input may be far larger than memory.
    const std::unique_ptr<FrameSource> looped = open_input(a.looped).source;
    InputOptions in = a.looped;
    in.path = a.input;
    const std::unique_ptr<FrameSource> input = open_input(in).source;
    if (input->grid().dims != looped->grid().dims)
        throw Error("metrics: " + a.input + " has a different grid (" + describe(input->grid()) + ") than " +
                    a.looped.path + " (" + describe(looped->grid()) + ")");
    const int available = input->frame_count() - a.start;
    const int count = a.used > 0 ? a.used : available;
    if (a.start < 0 || count < 2 || count > available)
        throw UsageError("metrics: --start " + std::to_string(a.start) + " --used " + std::to_string(count) +
                         " selects input frames [" + std::to_string(a.start) + ", " + std::to_string(a.start + count) +
                         "); " + a.input + " has frames [0, " + std::to_string(input->frame_count()) +
                         ") and the loop needs at least 2 (--used counts from --start)");
    FrameRange used(*input, a.start, count);
    const LoopMetrics own = measure_loop(used, used, false, a.threads);
    const LoopMetrics loop = measure_loop(*looped, used, true, a.threads);
    std::pair<FlameMetrics, FlameMetrics> flames;
    if (a.flame.enabled) {
        // The flame plays the input from --start to its end, not only the frames the bake used.
        FrameRange played(*input, a.start, available);
        flames = measure_flames(a, *looped, played);
    }
    if (a.json) {
        const nlohmann::json j = {{"loop", a.looped.path},
                                  {"input", a.input},
                                  {"start", a.start},
                                  {"used", count},
                                  {"frames", looped->frame_count()},
                                  {"metrics", metrics_json(loop)},
                                  {"input_metrics", metrics_json(own)}};
        nlohmann::json out = j;
        if (a.flame.enabled) {
            out["flame"] = flame_json(flames.first);
            out["input_flame"] = flame_json(flames.second);
        }
        std::printf("%s\n", out.dump(2).c_str());
        return;
    }
    MetricsTable table;
    table.add("input", own);
    table.add(a.looped.path, loop);
    table.print();
    if (a.flame.enabled) {
        std::printf("\n");
        print_flame_table({{"input", flames.second}, {a.looped.path, flames.first}});
    }
}

void add_metrics_command(CLI::App& app) {
    auto args = std::make_shared<MetricsArgs>();
    CLI::App* cmd = app.add_subcommand("metrics", "Measure how smooth a looped field is against its input");
    cmd->footer("Example:\n  loopfield metrics loop.lfld --input cache/ --start 0 --used 109 --json");
    add_input_options(*cmd, args->looped, "LOOP", "The looped field: an .lfld asset, or looped frames");
    cmd->add_option("--input", args->input,
                    "The input the loop was baked from, any input format (read with the same options)")
        ->required();
    cmd->add_option("--start", args->start, "The bake's start frame")->capture_default_str();
    cmd->add_option("--used", args->used, "Input frames the bake read from --start (its plan says; 0: all)");
    add_threads_option(*cmd, args->threads);
    cmd->add_flag("--json", args->json, "Print one JSON object (docs/cli.md gives its fields)");
    add_flame_options(*cmd, args->flame, false);
    add_quiet_flag(*cmd);
    cmd->callback([args] { run_metrics(*args); });
}

const CommandRegistrar metrics_registrar{"metrics", add_metrics_command};

}  // namespace
}  // namespace loopfield::cli
