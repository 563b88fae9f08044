// loopfield CLI — the options of the flame a loop drives, shared by `preview`, `metrics` and `demo`.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "loopfield/flame.hpp"

namespace loopfield::cli {

struct FlameArgs {
    bool enabled = true;
    int periods = 3;            // loop periods recorded after one of warm-up
    std::string emitter;        // "x,y,z"; empty: the flow line's first point
    double radius = 0.0;        // world units; 0: half a block side
    double height = 0.0;        // world units; > 0: an upright cylinder (a disc source)
    FlameOptions options;
};

/// Adds the flame's options to `command`: the switch `--flame/--no-flame` (default `on`), or
/// `--flame` alone when `on` is false, and --flame-periods, --emitter, --emitter-radius,
/// --emitter-height, --cooling, --smoke-fade, --exposure, --smoke-opacity.
void add_flame_options(CLI::App& command, FlameArgs& args, bool on);

/// The options with the emitter placed: as given, else default_flame_emitter() over `loop` (the
/// flow line of `provenance_json` when it has one). `axis`: the view axis; `threads`.
FlameOptions resolve_flame(const FlameArgs& args, FrameSource& loop, const std::string& provenance_json, int axis,
                           int threads);

/// The flame measures by name, as metrics_json does for the loop measures.
inline nlohmann::json flame_json(const FlameMetrics& m) {
    nlohmann::json j = nlohmann::json::object();
    for_each_flame_metric(m, [&](const char* name, auto value, const char*) { j[name] = value; });
    return j;
}

/// The table of the three flame measures, one row a flame (an input's row: its own jerk over its median).
void print_flame_table(const std::vector<std::pair<std::string, FlameMetrics>>& rows);

}  // namespace loopfield::cli
