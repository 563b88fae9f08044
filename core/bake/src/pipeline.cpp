#include "loopfield/pipeline.hpp"

#include "loopfield/encoder.hpp"

namespace loopfield {

std::shared_ptr<const Field> bake_field(FrameSource& input, const std::vector<ScalarSource*>& scalars,
                                        const BakePlan& plan, const EncodeOptions& encode, const BakeControl& control,
                                        const std::string& input_name, const ChannelSink& also) {
    FieldEncoder encoder(input.grid(), plan.frame_count(), input.fps(), encode, to_json(provenance_of(plan, input, input_name)));
    bake(
        input, scalars, plan,
        [&](int t, const Frame& frame, const std::vector<const ScalarFrame*>& channels) {
            if (also) also(t, frame, channels);
            encoder.add_frame(frame);
        },
        control);
    return encoder.finish();
}

std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control, const std::string& input_name,
                                        const FrameSink& also) {
    ChannelSink sink;
    if (also) sink = [&also](int t, const Frame& frame, const std::vector<const ScalarFrame*>&) { also(t, frame); };
    return bake_field(input, {}, plan, encode, control, input_name, sink);
}

std::shared_ptr<const Field> encode_frames(FrameSource& frames, const EncodeOptions& encode) {
    FieldEncoder encoder(frames.grid(), frames.frame_count(), frames.fps(), encode);
    for (int i = 0; i < frames.frame_count(); ++i) encoder.add_frame(*frames.load(i));
    return encoder.finish();
}

}  // namespace loopfield
