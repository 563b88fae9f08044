#include "loopfield/pipeline.hpp"

#include "loopfield/encoder.hpp"

namespace loopfield {

std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control, const std::string& input_name,
                                        const FrameSink& also) {
    FieldEncoder encoder(input.grid(), plan.frame_count(), input.fps(), encode, to_json(provenance_of(plan, input, input_name)));
    bake(
        input, plan,
        [&](int t, const Frame& frame) {
            if (also) also(t, frame);
            encoder.add_frame(frame);
        },
        control);
    return encoder.finish();
}

}  // namespace loopfield
