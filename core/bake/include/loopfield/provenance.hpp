// loopfield — what an asset records about its making: one struct, written into the asset as JSON
// and read back from it (by `loopfield export`, scripts, and anyone with a JSON parser).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "loopfield/bake.hpp"

namespace loopfield {

struct Provenance {
    std::string tool;  // "loopfield 0.1.0"

    // The input the bake read.
    std::string input_name;
    int input_frames = 0;
    double input_fps = 0.0;
    Grid input_grid;

    // The schedule.
    std::string schedule;  // "simple", "crossfade" or "staggered"
    int loop = 0, start = 0, blend = 0;
    double step = 0.0;
    int required_frames = 0;
    std::string projection;  // projected frames: their faces ("keep", "open", ...); empty when not projected

    // Staggered bakes only: empty flow line otherwise.
    FlowLine flowline;
    int block_count = 0, block_size = 0;
    std::vector<Block> blocks;  // centre and clipped voxel range of each
    std::vector<int> phases;    // each block's phase, in frames
    std::string phase, placement, overlap, fill;
    int seam_blend = 0;
    bool keep_variance = false;
    std::uint64_t uncovered_voxels = 0;

    bool staggered() const { return !flowline.points.empty(); }
};

/// What baking `plan` from `input` (named `input_name`) records.
Provenance provenance_of(const BakePlan& plan, const FrameSource& input, const std::string& input_name = {});

/// The JSON object an asset stores: {"tool", "input": {...}, "schedule": {...}}, "projection" when the
/// frames were projected, and, for staggered
/// bakes, "flowline", "block_count", "block_size", "blocks": [{"center", "begin", "end", "phase"}],
/// "phase", "placement", "overlap", "fill", "seam_blend", "keep_variance", "uncovered_voxels".
std::string to_json(const Provenance& provenance);

/// Reads what to_json() writes. Assets may carry any JSON object (other tools write their own), so an
/// absent key keeps its default; a key of the wrong type, or a staggered section (a "flowline") without
/// its blocks, is an Error naming `where` (the asset's path) and the key.
Provenance parse_provenance(const std::string& json, const std::string& where);

}  // namespace loopfield
