#include "loopfield/provenance.hpp"

#include <nlohmann/json.hpp>

#include "loopfield/error.hpp"
#include "loopfield/version.hpp"

namespace loopfield {
namespace {

using nlohmann::json;

json point(const glm::dvec3& p) { return {p.x, p.y, p.z}; }
json point(const glm::ivec3& p) { return {p.x, p.y, p.z}; }

// Reads JSON values into fields, naming the asset and the key when a value has the wrong type.
struct Reader {
    const std::string& where;

    [[noreturn]] void fail(const std::string& key, const json& value, const char* expected) const {
        throw Error(where + ": provenance " + key + " is not " + expected + ": " + value.dump());
    }
    const json* find(const json& object, const char* key) const {
        const auto it = object.find(key);
        return it == object.end() ? nullptr : &*it;
    }
    template <class T>
    void read(const json& object, const char* key, T& out) const {
        const json* v = find(object, key);
        if (!v) return;
        if constexpr (std::is_same_v<T, bool>) {
            if (!v->is_boolean()) fail(key, *v, "true or false");
        } else if constexpr (std::is_integral_v<T>) {
            if (!v->is_number_integer()) fail(key, *v, "an integer");
        } else if constexpr (std::is_floating_point_v<T>) {
            if (!v->is_number()) fail(key, *v, "a number");
        } else {
            if (!v->is_string()) fail(key, *v, "a string");
        }
        out = v->get<T>();
    }
    glm::dvec3 world_point(const json& v, const std::string& what) const {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
            fail(what, v, "[x, y, z]");
        return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    }
    glm::ivec3 voxel(const json& v, const std::string& what) const {
        if (!v.is_array() || v.size() != 3 || !v[0].is_number_integer() || !v[1].is_number_integer() ||
            !v[2].is_number_integer())
            fail(what, v, "[i, j, k]");
        return {v[0].get<int>(), v[1].get<int>(), v[2].get<int>()};
    }
    int positive_count(const json& object, const char* key) const {
        const json* v = find(object, key);
        if (!v || !v->is_number_integer() || v->get<long long>() < 1 || v->get<long long>() > 1 << 30)
            throw Error(where + ": provenance " + key + " is missing or not a positive integer");
        return v->get<int>();
    }
};

}  // namespace

Provenance provenance_of(const BakePlan& plan, const FrameSource& input, const std::string& input_name) {
    const BakeOptions& o = plan.options();
    const ScheduleOptions& s = plan.schedule().options();
    Provenance p;
    p.tool = std::string("loopfield ") + version_string();
    p.input_name = input_name;
    p.input_frames = input.frame_count();
    p.input_fps = input.fps();
    p.input_grid = input.grid();
    p.schedule = to_string(s.kind);
    p.loop = s.loop;
    p.start = s.start;
    p.blend = s.blend;
    p.step = s.step;
    p.required_frames = plan.required_frames();
    if (o.project) p.projection = describe(o.projection.faces);
    if (s.kind != ScheduleKind::staggered) return p;
    p.flowline = o.flowline;
    p.block_count = o.blocks;
    p.block_size = o.block_size;
    p.blocks = plan.blocks();
    for (int i = 0; i < plan.schedule().block_count(); ++i) p.phases.push_back(plan.schedule().phase(i));
    p.phase = to_string(o.phase);
    p.placement = to_string(o.placement);
    p.overlap = to_string(o.overlap);
    p.fill = to_string(o.fill);
    p.seam_blend = s.seam_blend;
    p.keep_variance = o.keep_variance;
    p.uncovered_voxels = plan.uncovered_voxels();
    return p;
}

std::string to_json(const Provenance& p) {
    json j;
    j["tool"] = p.tool;
    const Grid& g = p.input_grid;
    j["input"] = {{"name", p.input_name},   {"frames", p.input_frames},   {"fps", p.input_fps},
                  {"dims", point(g.dims)}, {"origin", point(g.origin)}, {"voxel_size", g.voxel_size}};
    j["schedule"] = {{"kind", p.schedule}, {"loop", p.loop}, {"start", p.start}, {"blend", p.blend},
                     {"step", p.step},     {"required_frames", p.required_frames}};
    if (!p.projection.empty()) j["projection"] = p.projection;
    if (p.staggered()) {
        json line = json::array(), blocks = json::array();
        for (const glm::dvec3& q : p.flowline.points) line.push_back(point(q));
        for (std::size_t i = 0; i < p.blocks.size(); ++i) {
            const Block& b = p.blocks[i];
            json block = {{"center", point(b.center)}, {"begin", point(b.begin)}, {"end", point(b.end)}};
            if (i < p.phases.size()) block["phase"] = p.phases[i];
            blocks.push_back(std::move(block));
        }
        j["flowline"] = line;
        j["block_count"] = p.block_count;
        j["block_size"] = p.block_size;
        j["blocks"] = blocks;
        j["phase"] = p.phase;
        j["placement"] = p.placement;
        j["overlap"] = p.overlap;
        j["fill"] = p.fill;
        j["seam_blend"] = p.seam_blend;
        j["keep_variance"] = p.keep_variance;
        j["uncovered_voxels"] = p.uncovered_voxels;
    }
    return j.dump();
}

Provenance parse_provenance(const std::string& text, const std::string& where) {
    const json j = json::parse(text, nullptr, false);
    if (!j.is_object()) throw Error(where + ": provenance is not a JSON object");
    const Reader r{where};
    Provenance p;
    r.read(j, "tool", p.tool);
    if (const json* in = r.find(j, "input"); in && in->is_object()) {
        r.read(*in, "name", p.input_name);
        r.read(*in, "frames", p.input_frames);
        r.read(*in, "fps", p.input_fps);
        r.read(*in, "voxel_size", p.input_grid.voxel_size);
        if (const json* d = r.find(*in, "dims")) p.input_grid.dims = r.voxel(*d, "input dims");
        if (const json* o = r.find(*in, "origin")) p.input_grid.origin = r.world_point(*o, "input origin");
    }
    if (const json* s = r.find(j, "schedule"); s && s->is_object()) {
        r.read(*s, "kind", p.schedule);
        r.read(*s, "loop", p.loop);
        r.read(*s, "start", p.start);
        r.read(*s, "blend", p.blend);
        r.read(*s, "step", p.step);
        r.read(*s, "required_frames", p.required_frames);
    }
    r.read(j, "projection", p.projection);
    const json* line = r.find(j, "flowline");
    if (!line) return p;
    if (!line->is_array()) throw Error(where + ": provenance flowline is not a list of [x, y, z] points");
    for (const json& q : *line) p.flowline.points.push_back(r.world_point(q, "flowline point"));
    p.block_count = r.positive_count(j, "block_count");
    p.block_size = r.positive_count(j, "block_size");
    const json* blocks = r.find(j, "blocks");
    if (!blocks || !blocks->is_array() || blocks->size() != std::size_t(p.block_count))
        throw Error(where + ": provenance blocks is not a list of the " + std::to_string(p.block_count) +
                    " blocks block_count gives");
    for (const json& block : *blocks) {
        if (!block.is_object() || !block.contains("center") || !block.contains("begin") || !block.contains("end"))
            throw Error(where + ": provenance block " + block.dump() + " lacks center, begin or end");
        Block b;
        b.center = r.world_point(block["center"], "block center");
        b.begin = r.voxel(block["begin"], "block begin");
        b.end = r.voxel(block["end"], "block end");
        p.blocks.push_back(b);
        if (block.contains("phase")) {
            int phase = 0;
            r.read(block, "phase", phase);
            p.phases.push_back(phase);
        }
    }
    r.read(j, "phase", p.phase);
    r.read(j, "placement", p.placement);
    r.read(j, "overlap", p.overlap);
    r.read(j, "fill", p.fill);
    r.read(j, "seam_blend", p.seam_blend);
    r.read(j, "keep_variance", p.keep_variance);
    r.read(j, "uncovered_voxels", p.uncovered_voxels);
    return p;
}

}  // namespace loopfield
