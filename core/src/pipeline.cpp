#include "loopfield/pipeline.hpp"

#include <nlohmann/json.hpp>

#include "loopfield/version.hpp"

namespace loopfield {

const char* version_string() { return LOOPFIELD_VERSION_STRING; }

namespace {
nlohmann::json point(const glm::dvec3& p) { return {p.x, p.y, p.z}; }
nlohmann::json point(const glm::ivec3& p) { return {p.x, p.y, p.z}; }
}  // namespace

std::string bake_provenance_json(const BakePlan& plan, const FrameSource& input, const std::string& input_name) {
    const Grid& g = input.grid();
    const BakeOptions& o = plan.options();
    const ScheduleOptions& s = plan.schedule().options();
    nlohmann::json j;
    j["tool"] = std::string("loopfield ") + version_string();
    j["input"] = {{"name", input_name},
                  {"frames", input.frame_count()},
                  {"fps", input.fps()},
                  {"dims", point(g.dims)},
                  {"origin", point(g.origin)},
                  {"voxel_size", g.voxel_size}};
    j["schedule"] = {{"kind", to_string(s.kind)}, {"loop", s.loop}, {"start", s.start}, {"blend", s.blend},
                     {"step", s.step}, {"required_frames", plan.required_frames()}};
    if (s.kind == ScheduleKind::staggered) {
        nlohmann::json line = nlohmann::json::array(), blocks = nlohmann::json::array();
        for (const glm::dvec3& p : o.flowline.points) line.push_back(point(p));
        for (std::size_t i = 0; i < plan.blocks().size(); ++i) {
            const Block& b = plan.blocks()[i];
            blocks.push_back({{"center", point(b.center)}, {"begin", point(b.begin)}, {"end", point(b.end)},
                              {"phase", plan.schedule().phase(int(i))}});
        }
        j["flowline"] = line;
        j["block_count"] = o.blocks;
        j["block_size"] = o.block_size;
        j["blocks"] = blocks;
        j["phase"] = to_string(o.phase);
        j["placement"] = to_string(o.placement);
        j["overlap"] = to_string(o.overlap);
        j["fill"] = to_string(o.fill);
        j["seam_blend"] = s.seam_blend;
        j["keep_variance"] = o.keep_variance;
        j["uncovered_voxels"] = plan.uncovered_voxels();
    }
    return j.dump();
}

std::shared_ptr<const Field> bake_field(FrameSource& input, const BakePlan& plan, const EncodeOptions& encode,
                                        const BakeControl& control, const std::string& input_name) {
    FieldEncoder encoder(input.grid(), plan.loop(), input.fps(), encode, bake_provenance_json(plan, input, input_name));
    bake(input, plan, [&](int, const Frame& frame) { encoder.add_frame(frame); }, control);
    return encoder.finish();
}

}  // namespace loopfield
