// loopfield C ABI / Python — the bake pipeline both front ends share, so that they
// produce the same bytes from the same input: plan, bake, encode, provenance.
#pragma once

#include <memory>
#include <string>

#include "loopfield/bake.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/metrics.hpp"

namespace loopfield::bridge {

/// The provenance JSON an asset baked by `plan` from `input` records: the input's grid,
/// frame count and rate, the schedule, flow line, blocks, fill, and the library version.
std::string bake_provenance(const BakePlan& plan, const FrameSource& input);

/// Bakes and encodes, streaming each output frame into the encoder. The plan must be
/// made for the input's grid (the front ends make it first, to report option errors apart
/// from input errors).
std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control);

/// Bakes into K dense frames (the input's grid and fps).
Sequence bake_dense(FrameSource& input, const BakePlan& plan, const BakeControl& control);

/// Encodes every frame of `frames` (K = its frame count); provenance "{}".
std::shared_ptr<const Field> encode_source(FrameSource& frames, const EncodeOptions& encode);

/// measure_loop over sources: the loop's frames against input frames [start, start + count)
/// (count <= 0: all from start). Throws Error if the grids differ.
LoopMetrics measure_sources(FrameSource& loop, FrameSource& input, int start, int count, bool periodic);

/// "0.1.0": the version of the library these front ends are built from.
const char* library_version_string();

}  // namespace loopfield::bridge
