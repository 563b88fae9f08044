#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <tiny_gltf.h>

#include "loopfield/io/gltf.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

// Builds test files with tinygltf directly (not through the writer under test).
struct ModelBuilder {
    tinygltf::Model model;

    ModelBuilder() {
        model.asset.version = "2.0";
        model.buffers.emplace_back();
        model.scenes.emplace_back();
        model.defaultScene = 0;
    }
    int accessor(const void* data, std::size_t bytes, int component, int type, std::size_t count) {
        auto& buf = model.buffers[0].data;
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = buf.size();
        v.byteLength = bytes;
        buf.insert(buf.end(), static_cast<const unsigned char*>(data), static_cast<const unsigned char*>(data) + bytes);
        model.bufferViews.push_back(v);
        tinygltf::Accessor a;
        a.bufferView = int(model.bufferViews.size()) - 1;
        a.componentType = component;
        a.type = type;
        a.count = count;
        model.accessors.push_back(a);
        return int(model.accessors.size()) - 1;
    }
    // A mesh with one primitive of `mode`; optional indices and a "_SPEED" hint.
    int mesh(const std::string& name, const std::vector<float>& xyz, int mode, const std::vector<std::uint16_t>& indices = {},
             const std::vector<float>& hint = {}) {
        tinygltf::Primitive p;
        p.mode = mode;
        p.attributes["POSITION"] = accessor(xyz.data(), xyz.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                                            xyz.size() / 3);
        if (!hint.empty())
            p.attributes["_SPEED"] = accessor(hint.data(), hint.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                              TINYGLTF_TYPE_SCALAR, hint.size());
        if (!indices.empty())
            p.indices = accessor(indices.data(), indices.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                 TINYGLTF_TYPE_SCALAR, indices.size());
        tinygltf::Mesh m;
        m.name = name;
        m.primitives.push_back(p);
        model.meshes.push_back(m);
        return int(model.meshes.size()) - 1;
    }
    int node(const std::string& name, int mesh, int parent = -1) {
        tinygltf::Node n;
        n.name = name;
        n.mesh = mesh;
        model.nodes.push_back(n);
        const int i = int(model.nodes.size()) - 1;
        if (parent < 0)
            model.scenes[0].nodes.push_back(i);
        else
            model.nodes[std::size_t(parent)].children.push_back(i);
        return i;
    }
    std::string save(const std::string& path) {
        tinygltf::TinyGLTF w;
        const bool glb = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
        EXPECT_TRUE(w.WriteGltfSceneToFile(&model, path, true, true, true, glb));
        return path;
    }
};

void expect_points(const FlowLine& line, const std::vector<glm::dvec3>& want) {
    ASSERT_EQ(line.points.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(line.points[i][c], want[i][c], 1e-5) << "point " << i;
}

TEST(GltfFlowline, LineStripInNestedNodeWorldTransform) {
    const std::string dir = test::scratch_dir("gltf_strip");
    ModelBuilder b;
    const int mesh = b.mesh("curve", {0, 0, 0, 1, 0, 0, 1, 2, 0}, TINYGLTF_MODE_LINE_STRIP);
    const int parent = b.node("rig", -1);
    b.model.nodes[std::size_t(parent)].translation = {10, 0, 0};
    b.model.nodes[std::size_t(parent)].scale = {2, 2, 2};
    const int child = b.node("line", mesh, parent);
    // 90 degrees about z: (x, y) -> (-y, x)
    b.model.nodes[std::size_t(child)].rotation = {0, 0, std::sin(M_PI / 4), std::cos(M_PI / 4)};
    const std::string path = b.save(dir + "/strip.gltf");
    const io::GltfFlowLine got = io::read_gltf_flowline_with_hints(path);
    EXPECT_EQ(got.node, "line");
    EXPECT_EQ(got.mesh, "curve");
    expect_points(got.line, {{10, 0, 0}, {10, 2, 0}, {6, 2, 0}});
    // A matrix node (column-major) works as well, and so does .glb.
    b.model.nodes[std::size_t(child)].rotation.clear();
    b.model.nodes[std::size_t(child)].matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1};
    expect_points(io::read_gltf_flowline(b.save(dir + "/matrix.glb")), {{10, 0, 10}, {12, 0, 10}, {12, 4, 10}});
}

TEST(GltfFlowline, LinesChainOutOfOrderWithDuplicatedVerticesAndHints) {
    const std::string dir = test::scratch_dir("gltf_lines");
    ModelBuilder b;
    // Segments listed as (B C) (A B) (D C), each with its own vertices; the path is B..A or A..D.
    const std::vector<float> xyz = {1, 0, 0, 2, 0, 0, /**/ 0, 0, 0, 1, 0, 0, /**/ 3, 0, 0, 2, 0, 0};
    const std::vector<float> speed = {1, 2, 0, 1, 3, 2};
    b.node("path", b.mesh("segments", xyz, TINYGLTF_MODE_LINE, {}, speed));
    const io::GltfFlowLine got = io::read_gltf_flowline_with_hints(b.save(dir + "/lines.gltf"), "segments");
    // Starts at the end that appears first in the buffer: A = (0, 0, 0) at vertex 2 (D is vertex 4).
    expect_points(got.line, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
    ASSERT_EQ(got.hints.count("_SPEED"), 1u);
    EXPECT_EQ(got.hints.at("_SPEED"), (std::vector<double>{0, 1, 2, 3}));
}

TEST(GltfFlowline, LinesThatDoNotChainAreRefused) {
    const std::string dir = test::scratch_dir("gltf_nochain");
    {
        ModelBuilder b;  // a T: three segments meet at (1, 0, 0)
        b.node("t", b.mesh("t", {0, 0, 0, 1, 0, 0, 2, 0, 0, 1, 1, 0}, TINYGLTF_MODE_LINE, {0, 1, 1, 2, 1, 3}));
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/t.gltf")); },
                           {"t.gltf", "do not chain", "3 segments meet at (1, 0, 0)"});
    }
    {
        ModelBuilder b;  // two separate pieces
        b.node("two", b.mesh("two", {0, 0, 0, 1, 0, 0, 5, 0, 0, 6, 0, 0}, TINYGLTF_MODE_LINE));
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/two.gltf")); },
                           {"two.gltf", "do not chain", "2 separate pieces"});
    }
    {
        ModelBuilder b;  // a closed triangle
        b.node("loop", b.mesh("loop", {0, 0, 0, 1, 0, 0, 0, 1, 0}, TINYGLTF_MODE_LINE, {0, 1, 1, 2, 2, 0}));
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/loop.gltf")); }, {"loop.gltf", "closed loop"});
    }
}

TEST(GltfFlowline, PicksByNodeOrMeshNameAndListsTheChoices) {
    const std::string dir = test::scratch_dir("gltf_pick");
    ModelBuilder b;
    b.node("main", b.mesh("spine", {0, 0, 0, 0, 0, 1}, TINYGLTF_MODE_LINE_STRIP));
    const int side = b.mesh("side", {0, 0, 0, 0, 1, 0}, TINYGLTF_MODE_LINE_STRIP);
    b.node("left", side);
    b.node("right", side);
    b.node("tri", b.mesh("surface", {0, 0, 0, 1, 0, 0, 0, 1, 0}, TINYGLTF_MODE_TRIANGLES));
    const std::string path = b.save(dir + "/many.gltf");
    test::expect_error([&] { io::read_gltf_flowline(path); },
                       {"many.gltf", "several lines", "--flowline-node", "node 'main' mesh 'spine'", "node 'right'"});
    expect_points(io::read_gltf_flowline(path, "main"), {{0, 0, 0}, {0, 0, 1}});
    expect_points(io::read_gltf_flowline(path, "spine"), {{0, 0, 0}, {0, 0, 1}});
    expect_points(io::read_gltf_flowline(path, "left"), {{0, 0, 0}, {0, 1, 0}});
    test::expect_error([&] { io::read_gltf_flowline(path, "side"); }, {"'side' is ambiguous", "node 'left'", "node 'right'"});
    test::expect_error([&] { io::read_gltf_flowline(path, "nope"); }, {"no node or mesh is called 'nope'", "mesh 'spine'"});
}

TEST(GltfFlowline, RefusesFilesWithoutUsableLines) {
    const std::string dir = test::scratch_dir("gltf_bad");
    {
        ModelBuilder b;
        b.node("tri", b.mesh("surface", {0, 0, 0, 1, 0, 0, 0, 1, 0}, TINYGLTF_MODE_TRIANGLES));
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/tri.gltf")); },
                           {"tri.gltf", "no LINE_STRIP or LINES", "mesh 'surface' TRIANGLES"});
    }
    {
        ModelBuilder b;  // integer positions (quantized): refused
        const std::vector<std::uint16_t> q = {0, 0, 0, 1, 0, 0};
        tinygltf::Primitive p;
        p.mode = TINYGLTF_MODE_LINE_STRIP;
        p.attributes["POSITION"] = b.accessor(q.data(), 12, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC3, 2);
        tinygltf::Mesh m;
        m.name = "quant";
        m.primitives.push_back(p);
        b.model.meshes.push_back(m);
        b.node("q", 0);
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/quant.gltf")); }, {"quant.gltf", "POSITION", "not float"});
    }
    {
        ModelBuilder b;
        b.node("dot", b.mesh("dot", {1, 1, 1, 1, 1, 1}, TINYGLTF_MODE_LINE_STRIP));
        test::expect_error([&] { io::read_gltf_flowline(b.save(dir + "/dot.gltf")); }, {"dot.gltf", "fewer than two distinct"});
    }
    std::ofstream(dir + "/junk.gltf") << "{ not json";
    test::expect_error([&] { io::read_gltf_flowline(dir + "/junk.gltf"); }, {"junk.gltf", "not a readable glTF"});
    test::expect_error([&] { io::read_gltf_flowline(dir + "/absent.glb"); }, {"absent.glb", "cannot open"});
}

TEST(GltfWriter, FlowlineAndDebugSceneReadBack) {
    const std::string dir = test::scratch_dir("gltf_write");
    FlowLine line{{{0.5, 0.5, 0.1}, {0.5, 0.6, 1.0}, {0.4, 0.5, 1.9}}};
    for (const char* name : {"/line.gltf", "/line.glb"}) {
        io::write_gltf_flowline(dir + name, line, "my line");
        expect_points(io::read_gltf_flowline(dir + name, "my line"), line.points);
    }
    io::DebugScene scene;
    scene.grid.dims = {10, 10, 20};
    scene.grid.voxel_size = 0.1;
    scene.flowline = line;
    scene.blocks = place_blocks(scene.grid, line, 4, 5);
    scene.streamlines = {{{0.2, 0.2, 0.2}, {0.2, 0.2, 0.5}, {0.3, 0.2, 0.8}}, {{0.1, 0.1, 0.1}}};
    io::write_gltf_debug_scene(dir + "/scene.glb", scene);
    // Our own reader finds each named line in it; the blocks are LINES boxes, which do not chain (closed).
    expect_points(io::read_gltf_flowline(dir + "/scene.glb", "flowline"), line.points);
    expect_points(io::read_gltf_flowline(dir + "/scene.glb", "streamline 0"), scene.streamlines[0]);
    test::expect_error([&] { io::read_gltf_flowline(dir + "/scene.glb", "streamline 1"); }, {"no node or mesh"});
    test::expect_error([&] { io::read_gltf_flowline(dir + "/scene.glb", "block 0"); }, {"do not chain"});
    tinygltf::Model m;
    std::string err, warn;
    tinygltf::TinyGLTF loader;
    ASSERT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, dir + "/scene.glb")) << err;
    int blocks = 0;
    for (const tinygltf::Node& n : m.nodes) blocks += n.name.rfind("block ", 0) == 0;
    EXPECT_EQ(blocks, 4);
    EXPECT_EQ(test::temp_files_in(dir), 0);
    FlowLine bad{{{0, 0, 0}}};
    test::expect_error([&] { io::write_gltf_flowline(dir + "/bad.gltf", bad); }, {"bad.gltf", "flow line"});
}

}  // namespace
}  // namespace loopfield
