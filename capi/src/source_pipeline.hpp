// loopfield C ABI / Python — what both front ends need beyond core's bake_field and
// bake_sequence (loopfield/pipeline.hpp, bake.hpp): encoding a source, metrics over sources.
#pragma once

#include <memory>
#include <string>

#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/metrics.hpp"

namespace loopfield::bridge {

/// Encodes every frame of `frames` (K = its frame count); provenance "{}".
std::shared_ptr<const Field> encode_source(FrameSource& frames, const EncodeOptions& encode);

/// measure_loop over sources: the loop's frames against input frames [start, start + count)
/// (count <= 0: all from start). Throws Error if the grids differ.
LoopMetrics measure_sources(FrameSource& loop, FrameSource& input, int start, int count, bool periodic);

}  // namespace loopfield::bridge
