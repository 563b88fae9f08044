// loopfield — input to compressed field in one pass: bake each output frame straight into the encoder.
#pragma once

#include <memory>
#include <string>

#include "loopfield/bake.hpp"
#include "loopfield/channels.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/provenance.hpp"

namespace loopfield {

/// Bakes and encodes, streaming each output frame into a FieldEncoder, so memory is the
/// bake's plus one frame group; the asset records provenance_of() the bake. `also`, if given,
/// sees each output frame too, before it is encoded (e.g. to write the dense loop as well).
std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control = {}, const std::string& input_name = {},
                                        const FrameSink& also = {});

/// The same, with scalar channels baked beside the velocity (channels.hpp): `also` sees each
/// output frame's velocity and channels; the asset holds the velocity.
std::shared_ptr<const Field> bake_field(FrameSource& input, const std::vector<ScalarSource*>& scalars,
                                        const BakePlan& plan, const EncodeOptions& encode, const BakeControl& control,
                                        const std::string& input_name, const ChannelSink& also);

/// Encodes every frame of a source that already loops (K = its frame count); provenance "{}".
std::shared_ptr<const Field> encode_frames(FrameSource& frames, const EncodeOptions& encode);

}  // namespace loopfield
