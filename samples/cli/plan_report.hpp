// loopfield CLI — what `bake --dry-run` reports: the plan, its coverage, memory and a measured time
// estimate, as text or JSON (docs/cli.md has the schema).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loopfield/bake.hpp"
#include "loopfield/channels.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/coverage.hpp"

namespace loopfield::cli {

/// The bake's time, from short measurements on this input and machine.
struct TimeEstimate {
    int frames_timed = 0;            // input frames read (and encoded) to time them
    double read_per_frame = 0.0;     // seconds per input frame read
    long long reads = 0;             // input frames the bake loads (BakeMemory::input_loads)
    int frames_baked = 0;            // output frames baked from the timed frames held in memory
    double bake_first = 0.0;         // seconds to the first output frame (temporal mean pass included)
    double bake_per_frame = 0.0;     // seconds per further output frame
    double encode_per_frame = 0.0;   // seconds per frame, one group encoded with the bake's options; 0: no encoding
    double read_seconds = 0.0, bake_seconds = 0.0, encode_seconds = 0.0, total_seconds = 0.0;
    std::string basis;               // how, in words
};

/// Times reading a few input frames (and the same frames of each of `channels`) from the plan's
/// start, baking the first output frames from them (held in memory, so only the velocity's blending
/// is timed), and encoding one frame group when `encode` is given; scales each to the whole bake.
TimeEstimate estimate_bake_time(FrameSource& input, const BakePlan& plan, const BakeMemory& memory,
                                const EncodeOptions* encode, const std::vector<ScalarSource*>& channels = {});

/// Everything a dry run found, for print_dry_run() and dry_run_json().
struct DryRun {
    std::string input_path;
    int input_frames = 0;
    std::string out_path;        // may be empty
    const EncodeOptions* encode = nullptr;  // .lfld output
    std::vector<std::string> choices;       // Choice::summary() lines
    const BakePlan* plan = nullptr;
    BakeCoverage coverage;
    BakeMemory memory;
    TimeEstimate time;
};

void print_dry_run(const DryRun& d);
nlohmann::json dry_run_json(const DryRun& d);

/// "1.2 GiB", "340 MiB", "12 KiB".
std::string bytes_text(std::size_t bytes);

}  // namespace loopfield::cli
