// loopfield — input to compressed field in one pass: bake each output frame straight into the encoder.
#pragma once

#include <memory>
#include <string>

#include "loopfield/bake.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"

namespace loopfield {

/// What an asset baked by `plan` from `input` records about its making, as a JSON object:
/// the tool and version, the input (`input_name`, frames, rate, grid), the schedule and the
/// frames it needs, and for staggered bakes the flow line, blocks (count, size, and each
/// block's centre and clipped voxel range), fill, and the voxels no block covers.
std::string bake_provenance_json(const BakePlan& plan, const FrameSource& input, const std::string& input_name = {});

/// Bakes and encodes, streaming each output frame into a FieldEncoder, so memory is the
/// bake's plus one frame group; the asset's provenance is bake_provenance_json().
std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control = {}, const std::string& input_name = {});

}  // namespace loopfield
