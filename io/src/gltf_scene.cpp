#include <algorithm>
#include <array>
#include <cstring>
#include <limits>

#include "gltf_model.hpp"
#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/gltf.hpp"

namespace loopfield::io {
namespace gltf_detail {

void save_model(const std::string& path, const tinygltf::Model& model) {
    const bool binary = lower_extension(path) == "glb";
    write_file_atomically(path, [&](std::ostream& out) {
        tinygltf::TinyGLTF writer;
        if (!writer.WriteGltfSceneToStream(&model, out, !binary, binary)) throw Error(path + ": glTF serialization failed");
    });
}

}  // namespace gltf_detail

namespace {

// Builds a glTF model of coloured line meshes, all in one buffer.
class LineSceneBuilder {
public:
    explicit LineSceneBuilder(const std::string& scene_name) {
        model_.asset.version = "2.0";
        model_.asset.generator = "loopfield";
        model_.buffers.emplace_back();
        model_.extensionsUsed.push_back("KHR_materials_unlit");
        tinygltf::Scene scene;
        scene.name = scene_name;
        model_.scenes.push_back(scene);
        model_.defaultScene = 0;
    }

    int material(const std::string& name, const std::array<double, 4>& rgba) {
        tinygltf::Material m;
        m.name = name;
        m.pbrMetallicRoughness.baseColorFactor = {rgba[0], rgba[1], rgba[2], rgba[3]};
        m.pbrMetallicRoughness.metallicFactor = 0.0;
        m.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
        model_.materials.push_back(m);
        return int(model_.materials.size()) - 1;
    }

    /// A mesh of one line primitive: LINE_STRIP through `points`, or LINES over `indices` pairs.
    int line_mesh(const std::string& name, const std::vector<glm::dvec3>& points, const std::vector<std::uint32_t>& indices,
                  int material) {
        tinygltf::Primitive prim;
        prim.mode = indices.empty() ? TINYGLTF_MODE_LINE_STRIP : TINYGLTF_MODE_LINE;
        prim.material = material;
        prim.attributes["POSITION"] = positions(points);
        if (!indices.empty()) {
            const int view = add_view(indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
            tinygltf::Accessor a;
            a.bufferView = view;
            a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
            a.type = TINYGLTF_TYPE_SCALAR;
            a.count = indices.size();
            model_.accessors.push_back(a);
            prim.indices = int(model_.accessors.size()) - 1;
        }
        tinygltf::Mesh mesh;
        mesh.name = name;
        mesh.primitives.push_back(prim);
        model_.meshes.push_back(mesh);
        return int(model_.meshes.size()) - 1;
    }

    /// A node; parent -1 puts it at the scene's root.
    int node(const std::string& name, int mesh, int parent = -1) {
        tinygltf::Node n;
        n.name = name;
        n.mesh = mesh;
        model_.nodes.push_back(n);
        const int index = int(model_.nodes.size()) - 1;
        if (parent < 0)
            model_.scenes[0].nodes.push_back(index);
        else
            model_.nodes[std::size_t(parent)].children.push_back(index);
        return index;
    }

    /// A wire box: 8 corners, 12 edges as LINES.
    int box_mesh(const std::string& name, const glm::dvec3& lo, const glm::dvec3& hi, int material) {
        std::vector<glm::dvec3> corners;
        for (int i = 0; i < 8; ++i) corners.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
        static const std::vector<std::uint32_t> edges = {0, 1, 2, 3, 4, 5, 6, 7, 0, 2, 1, 3,
                                                         4, 6, 5, 7, 0, 4, 1, 5, 2, 6, 3, 7};
        return line_mesh(name, corners, edges, material);
    }

    const tinygltf::Model& model() const { return model_; }

private:
    int add_view(const void* data, std::size_t bytes, int target) {
        std::vector<unsigned char>& buf = model_.buffers[0].data;
        buf.resize((buf.size() + 3) / 4 * 4, 0);  // accessor data aligned to 4 bytes
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = buf.size();
        v.byteLength = bytes;
        v.target = target;
        const auto* p = static_cast<const unsigned char*>(data);
        buf.insert(buf.end(), p, p + bytes);
        model_.bufferViews.push_back(v);
        return int(model_.bufferViews.size()) - 1;
    }

    int positions(const std::vector<glm::dvec3>& points) {
        std::vector<float> xyz;
        std::vector<double> lo(3, std::numeric_limits<double>::max()), hi(3, std::numeric_limits<double>::lowest());
        for (const glm::dvec3& p : points)
            for (int c = 0; c < 3; ++c) {
                xyz.push_back(float(p[c]));
                lo[std::size_t(c)] = std::min(lo[std::size_t(c)], double(float(p[c])));
                hi[std::size_t(c)] = std::max(hi[std::size_t(c)], double(float(p[c])));
            }
        tinygltf::Accessor a;
        a.bufferView = add_view(xyz.data(), xyz.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.type = TINYGLTF_TYPE_VEC3;
        a.count = points.size();
        a.minValues = lo;
        a.maxValues = hi;
        model_.accessors.push_back(a);
        return int(model_.accessors.size()) - 1;
    }

    tinygltf::Model model_;
};

void check_line(const std::string& path, const FlowLine& line) {
    try {
        line.validate();
    } catch (const Error& e) {
        throw Error(path + ": flow line: " + e.what());
    }
}

}  // namespace

void write_gltf_flowline(const std::string& path, const FlowLine& line, const std::string& name) {
    check_line(path, line);
    LineSceneBuilder b("flow line");
    b.node(name, b.line_mesh(name, line.points, {}, b.material("flowline", {1.0, 0.85, 0.1, 1.0})));
    gltf_detail::save_model(path, b.model());
}

void write_gltf_debug_scene(const std::string& path, const DebugScene& scene) {
    try {
        scene.grid.validate();
    } catch (const Error& e) {
        throw Error(path + ": " + e.what());
    }
    check_line(path, scene.flowline);
    LineSceneBuilder b(scene.title);
    b.node("domain", b.box_mesh("domain", scene.grid.bounds_min(), scene.grid.bounds_max(),
                                b.material("domain", {0.6, 0.6, 0.6, 1.0})));
    b.node("flowline", b.line_mesh("flowline", scene.flowline.points, {}, b.material("flowline", {1.0, 0.85, 0.1, 1.0})));
    const int block_material = b.material("block", {0.2, 0.8, 1.0, 1.0});
    const int blocks = b.node("blocks", -1);
    for (std::size_t i = 0; i < scene.blocks.size(); ++i) {
        const Block& block = scene.blocks[i];
        if (block.empty()) continue;
        const glm::dvec3 lo = scene.grid.origin + glm::dvec3(block.begin) * scene.grid.voxel_size;
        const glm::dvec3 hi = scene.grid.origin + glm::dvec3(block.end) * scene.grid.voxel_size;
        const std::string name = "block " + std::to_string(i);
        b.node(name, b.box_mesh(name, lo, hi, block_material), blocks);
    }
    const int stream_material = b.material("streamline", {1.0, 0.35, 0.1, 1.0});
    const int streams = b.node("streamlines", -1);
    for (std::size_t i = 0; i < scene.streamlines.size(); ++i) {
        if (scene.streamlines[i].size() < 2) continue;
        const std::string name = "streamline " + std::to_string(i);
        b.node(name, b.line_mesh(name, scene.streamlines[i], {}, stream_material), streams);
    }
    gltf_detail::save_model(path, b.model());
}

}  // namespace loopfield::io
