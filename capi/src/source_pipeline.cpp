#include "source_pipeline.hpp"

#include "sources.hpp"
#include "loopfield/encoder.hpp"

namespace loopfield::bridge {

std::shared_ptr<const Field> encode_source(FrameSource& frames, const EncodeOptions& encode) {
    FieldEncoder encoder(frames.grid(), frames.frame_count(), frames.fps(), encode);
    for (int i = 0; i < frames.frame_count(); ++i) encoder.add_frame(*frames.load(i));
    return encoder.finish();
}

LoopMetrics measure_sources(FrameSource& loop, FrameSource& input, int start, int count, bool periodic) {
    if (loop.grid() != input.grid())
        throw Error("metrics: the loop's grid (" + describe(loop.grid()) + ") differs from the input's (" +
                    describe(input.grid()) + ")");
    FrameRange used(input, start, count > 0 ? count : input.frame_count() - start);
    return measure_loop(loop, used, periodic);
}

}  // namespace loopfield::bridge
