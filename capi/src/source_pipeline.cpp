#include "source_pipeline.hpp"

#include "sources.hpp"
#include "loopfield/encoder.hpp"

namespace loopfield::bridge {

std::shared_ptr<const Field> encode_source(FrameSource& frames, const EncodeOptions& encode) {
    FieldEncoder encoder(frames.grid(), frames.frame_count(), frames.fps(), encode);
    for (int i = 0; i < frames.frame_count(); ++i) encoder.add_frame(*frames.load(i));
    return encoder.finish();
}

namespace {
std::vector<const Frame*> pointers(const std::vector<std::shared_ptr<const Frame>>& frames) {
    std::vector<const Frame*> p;
    for (const auto& f : frames) p.push_back(f.get());
    return p;
}
}  // namespace

LoopMetrics measure_sources(FrameSource& loop, FrameSource& input, int start, int count, bool periodic) {
    if (loop.grid() != input.grid())
        throw Error("metrics: the loop's grid (" + describe(loop.grid()) + ") differs from the input's (" +
                    describe(input.grid()) + ")");
    const auto loop_frames = load_frames(loop);
    const auto input_frames = load_frames(input, start, count > 0 ? count : -1);
    return measure_loop(loop.grid(), pointers(loop_frames), pointers(input_frames), periodic);
}

}  // namespace loopfield::bridge
