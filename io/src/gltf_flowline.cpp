#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "gltf_model.hpp"
#include "loopfield/error.hpp"
#include "io_util.hpp"
#include "loopfield/io/gltf.hpp"

namespace loopfield::io {
using detail::fail;
namespace gltf_detail {

namespace {
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
    return true;
}
}  // namespace

tinygltf::Model load_model(const std::string& path) {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw Error(path + ": cannot open for reading");
    char magic[4] = {};
    probe.read(magic, 4);
    const bool binary = probe.gcount() == 4 && std::memcmp(magic, "glTF", 4) == 0;
    probe.close();

    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(skip_image, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                           : loader.LoadASCIIFromFile(&model, &err, &warn, path);
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        throw Error(path + ": not a readable glTF 2.0 file: " + (err.empty() ? "unknown error" : err));
    }
    return model;
}

}  // namespace gltf_detail

namespace {

std::string quoted(const std::string& s) { return "'" + s + "'"; }

glm::dmat4 local_matrix(const tinygltf::Node& n) {
    if (n.matrix.size() == 16) {
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = n.matrix[std::size_t(4 * c + r)];  // glTF is column-major
        return m;
    }
    glm::dmat4 m(1.0);
    if (n.translation.size() == 3) m = glm::translate(m, {n.translation[0], n.translation[1], n.translation[2]});
    if (n.rotation.size() == 4)
        m = m * glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
    if (n.scale.size() == 3) m = glm::scale(m, {n.scale[0], n.scale[1], n.scale[2]});
    return m;
}

// Components of every element of an accessor, as doubles, checked against the buffer's size.
std::vector<double> read_accessor(const std::string& path, const tinygltf::Model& model, int index, int want_type,
                                  bool float_only, const std::string& what) {
    if (index < 0 || std::size_t(index) >= model.accessors.size()) fail(path, what + " refers to a missing accessor");
    const tinygltf::Accessor& a = model.accessors[std::size_t(index)];
    if (a.type != want_type)
        fail(path, what + " has accessor type " + std::to_string(a.type) + " components; expected " +
                       std::to_string(want_type));
    if (float_only && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        fail(path, what + " is not float (component type " + std::to_string(a.componentType) +
                       "); quantized or normalized positions are not supported");
    if (a.sparse.isSparse) fail(path, what + " is a sparse accessor, which is not supported");
    const int comps = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    if (comps <= 0) fail(path, what + " has an invalid accessor type");
    // The count is the file's claim: bounded before it sizes anything, and every offset below is
    // checked against the buffer in arithmetic that cannot wrap (counts and offsets < 2^40).
    constexpr std::size_t max_count = std::size_t(1) << 24;  // 16M points: far more than any flow line
    if (a.count > max_count)
        fail(path, what + " claims " + std::to_string(a.count) + " elements; at most " + std::to_string(max_count) +
                       " are read");
    if (a.bufferView < 0) return std::vector<double>(a.count * std::size_t(comps), 0.0);  // all zeros, as glTF says
    if (std::size_t(a.bufferView) >= model.bufferViews.size()) fail(path, what + " refers to a missing buffer view");
    const tinygltf::BufferView& view = model.bufferViews[std::size_t(a.bufferView)];
    if (view.buffer < 0 || std::size_t(view.buffer) >= model.buffers.size())
        fail(path, what + " refers to a missing buffer");
    const std::vector<unsigned char>& data = model.buffers[std::size_t(view.buffer)].data;
    const int stride = a.ByteStride(view);
    const int csize = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    if (stride <= 0 || csize <= 0) fail(path, what + " has an invalid stride or component type");
    constexpr std::size_t max_offset = std::size_t(1) << 40;
    if (view.byteOffset > max_offset || a.byteOffset > max_offset || view.byteLength > max_offset)
        fail(path, what + " has an offset or length past any buffer");
    const std::size_t begin = view.byteOffset + a.byteOffset;
    if (a.count > 0) {
        const std::size_t last = begin + (a.count - 1) * std::size_t(stride) + std::size_t(comps * csize);
        if (last > view.byteOffset + view.byteLength || last > data.size())
            fail(path, what + " reads past the end of its buffer");
    }
    std::vector<double> out(a.count * std::size_t(comps), 0.0);
    for (std::size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < comps; ++c) {
            const unsigned char* p = data.data() + begin + i * std::size_t(stride) + std::size_t(c * csize);
            double v = 0;
            switch (a.componentType) {
                case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); v = f; break; }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *p; break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t u; std::memcpy(&u, p, 2); v = u; break; }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t u; std::memcpy(&u, p, 4); v = u; break; }
                default: fail(path, what + " has unsupported component type " + std::to_string(a.componentType));
            }
            out[i * std::size_t(comps) + std::size_t(c)] = v;
        }
    return out;
}

// One line primitive as placed by one node.
struct Candidate {
    std::string node, mesh;
    int mesh_index = 0, primitive = 0;
    glm::dmat4 world{1.0};

    std::string label(const tinygltf::Model& model) const {
        const tinygltf::Primitive& p = model.meshes[std::size_t(mesh_index)].primitives[std::size_t(primitive)];
        return "node " + quoted(node) + " mesh " + quoted(mesh) + " primitive " + std::to_string(primitive) + " (" +
               (p.mode == TINYGLTF_MODE_LINE ? "LINES" : "LINE_STRIP") + ")";
    }
};

bool is_line(const tinygltf::Primitive& p) { return p.mode == TINYGLTF_MODE_LINE || p.mode == TINYGLTF_MODE_LINE_STRIP; }

std::vector<Candidate> find_lines(const std::string& path, const tinygltf::Model& model) {
    std::vector<Candidate> out;
    std::set<int> placed_meshes;
    std::function<void(int, const glm::dmat4&, int)> visit = [&](int index, const glm::dmat4& parent, int depth) {
        if (index < 0 || std::size_t(index) >= model.nodes.size()) fail(path, "refers to a missing node " + std::to_string(index));
        if (depth > 256) fail(path, "node hierarchy is deeper than 256 levels (a cycle?)");
        const tinygltf::Node& node = model.nodes[std::size_t(index)];
        const glm::dmat4 world = parent * local_matrix(node);
        if (node.mesh >= 0) {
            if (std::size_t(node.mesh) >= model.meshes.size()) fail(path, "node " + quoted(node.name) + " refers to a missing mesh");
            placed_meshes.insert(node.mesh);
            const tinygltf::Mesh& mesh = model.meshes[std::size_t(node.mesh)];
            for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
                if (is_line(mesh.primitives[p])) out.push_back({node.name, mesh.name, node.mesh, int(p), world});
        }
        for (int child : node.children) visit(child, world, depth + 1);
    };
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int scene = model.defaultScene >= 0 && std::size_t(model.defaultScene) < model.scenes.size() ? model.defaultScene : 0;
        roots = model.scenes[std::size_t(scene)].nodes;
    } else {
        std::set<int> children;
        for (const tinygltf::Node& n : model.nodes) children.insert(n.children.begin(), n.children.end());
        for (int i = 0; i < int(model.nodes.size()); ++i)
            if (!children.count(i)) roots.push_back(i);
    }
    for (int r : roots) visit(r, glm::dmat4(1.0), 0);
    // Meshes no node places: read in their own coordinates rather than ignored.
    for (int m = 0; m < int(model.meshes.size()); ++m) {
        if (placed_meshes.count(m)) continue;
        const tinygltf::Mesh& mesh = model.meshes[std::size_t(m)];
        for (std::size_t p = 0; p < mesh.primitives.size(); ++p)
            if (is_line(mesh.primitives[p])) out.push_back({"", mesh.name, m, int(p), glm::dmat4(1.0)});
    }
    return out;
}

std::string list_lines(const tinygltf::Model& model, const std::vector<Candidate>& c) {
    std::string s;
    for (const Candidate& x : c) s += std::string(s.empty() ? "" : "; ") + x.label(model);
    return s;
}

std::string list_meshes(const tinygltf::Model& model) {
    static const char* modes[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP", "TRIANGLES", "TRIANGLE_STRIP", "TRIANGLE_FAN"};
    std::string s;
    for (const tinygltf::Mesh& m : model.meshes)
        for (const tinygltf::Primitive& p : m.primitives)
            s += std::string(s.empty() ? "" : "; ") + "mesh " + quoted(m.name) + " " +
                 (p.mode >= 0 && p.mode <= 6 ? modes[p.mode] : "mode " + std::to_string(p.mode));
    return s.empty() ? "no meshes" : s;
}

// Orders the segments of a LINES primitive into one open path of vertex ids (see the header).
std::vector<int> chain_segments(const std::string& path, const std::string& what, const std::vector<int>& ends,
                                const std::vector<glm::dvec3>& id_position) {
    std::map<int, std::vector<std::size_t>> touching;  // vertex id -> segments
    std::vector<std::array<int, 2>> segments;
    for (std::size_t i = 0; i + 1 < ends.size(); i += 2) {
        if (ends[i] == ends[i + 1]) continue;  // a zero-length segment adds nothing to the path
        touching[ends[i]].push_back(segments.size());
        touching[ends[i + 1]].push_back(segments.size());
        segments.push_back({ends[i], ends[i + 1]});
    }
    if (segments.empty()) fail(path, what + " has no segment of non-zero length");
    auto where = [&](int id) {
        const glm::dvec3 p = id_position[std::size_t(id)];
        char buf[96];
        std::snprintf(buf, sizeof buf, "(%g, %g, %g)", p.x, p.y, p.z);
        return std::string(buf);
    };
    std::vector<int> open_ends;
    for (const auto& [id, segs] : touching) {
        if (segs.size() > 2)
            fail(path, what + ": LINES segments do not chain into one path: " + std::to_string(segs.size()) +
                           " segments meet at " + where(id));
        if (segs.size() == 1) open_ends.push_back(id);
    }
    if (open_ends.empty()) fail(path, what + ": LINES segments form a closed loop; a flow line needs two ends");
    // Start at the end that appears first in the buffer.
    int start = -1;
    for (int id : ends)
        if (std::find(open_ends.begin(), open_ends.end(), id) != open_ends.end()) { start = id; break; }
    std::vector<int> order{start};
    std::vector<bool> used(segments.size(), false);
    for (int at = start;;) {
        std::size_t next = segments.size();
        for (std::size_t s : touching[at])
            if (!used[s]) next = s;
        if (next == segments.size()) break;
        used[next] = true;
        at = segments[next][0] == at ? segments[next][1] : segments[next][0];
        order.push_back(at);
    }
    const std::size_t walked = std::size_t(std::count(used.begin(), used.end(), true));
    if (walked != segments.size())
        fail(path, what + ": LINES segments do not chain into one path: " + std::to_string(open_ends.size() / 2) +
                       " separate pieces (" + std::to_string(walked) + " of " + std::to_string(segments.size()) +
                       " segments connect to the start " + where(start) + ")");
    return order;
}

GltfFlowLine extract(const std::string& path, const tinygltf::Model& model, const Candidate& c) {
    const tinygltf::Primitive& prim = model.meshes[std::size_t(c.mesh_index)].primitives[std::size_t(c.primitive)];
    const std::string what = c.label(model);
    const auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) fail(path, what + " has no POSITION attribute");
    const std::vector<double> pos = read_accessor(path, model, pos_it->second, TINYGLTF_TYPE_VEC3, true, what + " POSITION");
    const std::size_t vertex_count = pos.size() / 3;

    std::vector<int> indices;
    if (prim.indices >= 0) {
        const std::vector<double> raw = read_accessor(path, model, prim.indices, TINYGLTF_TYPE_SCALAR, false, what + " indices");
        const tinygltf::Accessor& ia = model.accessors[std::size_t(prim.indices)];
        if (ia.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
            fail(path, what + " has float indices; glTF indices are unsigned integers");
        for (double v : raw) {
            if (!(v >= 0.0 && v < double(vertex_count)))
                fail(path, what + " has index " + std::to_string(v) + " outside its " + std::to_string(vertex_count) +
                               " vertices");
            indices.push_back(int(v));
        }
    } else {
        for (std::size_t i = 0; i < vertex_count; ++i) indices.push_back(int(i));
    }

    // Vertices with equal positions are one point (exporters often duplicate them per segment).
    std::map<std::array<double, 3>, int> id_of;
    std::vector<int> vertex_id(vertex_count);
    std::vector<glm::dvec3> id_position;
    std::vector<std::size_t> id_vertex;  // first vertex of each id, for the hints
    for (std::size_t v = 0; v < vertex_count; ++v) {
        const std::array<double, 3> key{pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
        auto [it, fresh] = id_of.emplace(key, int(id_position.size()));
        if (fresh) {
            id_position.push_back({key[0], key[1], key[2]});
            id_vertex.push_back(v);
        }
        vertex_id[v] = it->second;
    }
    std::vector<int> ids;
    for (int i : indices) ids.push_back(vertex_id[std::size_t(i)]);
    if (prim.mode == TINYGLTF_MODE_LINE) {
        if (ids.size() % 2 != 0) fail(path, what + " is LINES with an odd vertex count " + std::to_string(ids.size()));
        ids = chain_segments(path, what, ids, id_position);
    } else {
        ids.erase(std::unique(ids.begin(), ids.end()), ids.end());  // repeated points add no length
    }
    if (ids.size() < 2) fail(path, what + " has fewer than two distinct points");

    GltfFlowLine out;
    out.node = c.node;
    out.mesh = c.mesh;
    for (int id : ids) out.line.points.push_back(glm::dvec3(c.world * glm::dvec4(id_position[std::size_t(id)], 1.0)));
    for (const auto& [name, accessor] : prim.attributes) {
        if (name.empty() || name[0] != '_') continue;
        const tinygltf::Accessor& a = model.accessors.at(std::size_t(accessor));
        if (a.type != TINYGLTF_TYPE_SCALAR || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) continue;  // not a hint we read
        const std::vector<double> values = read_accessor(path, model, accessor, TINYGLTF_TYPE_SCALAR, true, what + " " + name);
        if (values.size() != vertex_count) fail(path, what + " attribute " + name + " does not have one value per vertex");
        std::vector<double>& hint = out.hints[name];
        for (int id : ids) hint.push_back(values[id_vertex[std::size_t(id)]]);
    }
    try {
        out.line.validate();
    } catch (const Error& e) {
        fail(path, what + ": " + e.what());
    }
    return out;
}

}  // namespace

GltfFlowLine read_gltf_flowline_with_hints(const std::string& path, const std::string& name) {
    const tinygltf::Model model = gltf_detail::load_model(path);
    const std::vector<Candidate> lines = find_lines(path, model);
    if (lines.empty())
        fail(path, "holds no LINE_STRIP or LINES primitive to use as a flow line (found: " + list_meshes(model) + ")");
    std::vector<Candidate> picked;
    for (const Candidate& c : lines)
        if (name.empty() || c.node == name || c.mesh == name) picked.push_back(c);
    if (picked.empty())
        fail(path, "no node or mesh is called " + quoted(name) + " (lines here: " + list_lines(model, lines) + ")");
    if (picked.size() > 1)
        fail(path, (name.empty() ? std::string("holds several lines; pick one by node or mesh name (--flowline-node)")
                                 : "the name " + quoted(name) + " is ambiguous") +
                       ": " + list_lines(model, picked));
    return extract(path, model, picked.front());
}

FlowLine read_gltf_flowline(const std::string& path, const std::string& name) {
    return read_gltf_flowline_with_hints(path, name).line;
}

}  // namespace loopfield::io
