#include "pipeline.hpp"

#include <nlohmann/json.hpp>

#include "sources.hpp"

#ifndef LOOPFIELD_VERSION_STRING
#error "LOOPFIELD_VERSION_STRING must be defined by the build"
#endif

namespace loopfield::bridge {

const char* library_version_string() { return LOOPFIELD_VERSION_STRING; }

std::string bake_provenance(const BakePlan& plan, const FrameSource& input) {
    const Grid& g = input.grid();
    const BakeOptions& o = plan.options();
    const ScheduleOptions& s = o.schedule;
    nlohmann::json j;
    j["tool"] = std::string("loopfield ") + library_version_string();
    j["input"] = {{"frames", input.frame_count()},
                  {"fps", input.fps()},
                  {"dims", {g.dims.x, g.dims.y, g.dims.z}},
                  {"origin", {g.origin.x, g.origin.y, g.origin.z}},
                  {"voxel_size", g.voxel_size}};
    j["schedule"] = {{"kind", to_string(s.kind)}, {"loop", s.loop}, {"start", s.start}, {"blend", s.blend},
                     {"step", s.step}, {"required_frames", plan.required_frames()}};
    if (s.kind == ScheduleKind::staggered) {
        nlohmann::json line = nlohmann::json::array();
        for (const glm::dvec3& p : o.flowline.points) line.push_back({p.x, p.y, p.z});
        j["flowline"] = line;
        j["blocks"] = o.blocks;
        j["block_size"] = o.block_size;
        j["fill"] = to_string(o.fill);
        j["uncovered_voxels"] = plan.uncovered_voxels();
    }
    return j.dump();
}

std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control) {
    FieldEncoder encoder(input.grid(), plan.loop(), input.fps(), encode, bake_provenance(plan, input));
    bake(input, plan, [&](int, const Frame& frame) { encoder.add_frame(frame); }, control);
    return encoder.finish();
}

Sequence bake_dense(FrameSource& input, const BakePlan& plan, const BakeControl& control) {
    Sequence out;
    out.grid = input.grid();
    out.fps = input.fps();
    out.frames.reserve(std::size_t(plan.loop()));
    bake(input, plan, [&](int, const Frame& frame) { out.frames.push_back(frame); }, control);
    return out;
}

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
