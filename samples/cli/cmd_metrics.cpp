// `loopfield metrics LOOP --input INPUT`: both lists of loop measures, as a table or JSON.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "input.hpp"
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
};

void run_metrics(const MetricsArgs& a) {
    // Both streamed, a few frames at a time: a loop and its input may be far larger than memory.
    const std::unique_ptr<FrameSource> looped = open_input(a.looped);
    InputOptions in = a.looped;
    in.path = a.input;
    const std::unique_ptr<FrameSource> input = open_input(in);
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
    if (a.json) {
        const nlohmann::json j = {{"loop", a.looped.path},
                                  {"input", a.input},
                                  {"start", a.start},
                                  {"used", count},
                                  {"frames", looped->frame_count()},
                                  {"metrics", metrics_json(loop)},
                                  {"input_metrics", metrics_json(own)}};
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    MetricsTable table;
    table.add("input", own);
    table.add(a.looped.path, loop);
    table.print();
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
    add_quiet_flag(*cmd);
    cmd->callback([args] { run_metrics(*args); });
}

const CommandRegistrar metrics_registrar{"metrics", add_metrics_command};

}  // namespace
}  // namespace loopfield::cli
