// `loopfield export` end to end from a baked .lfld: every format, read back with loopfield::io.
#include <algorithm>
#include <filesystem>

#include <tiny_gltf.h>

#include "loopfield/bake.hpp"
#include "loopfield/field.hpp"
#include "loopfield/encoder.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/gltf.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/pipeline.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif
#include "test_util.hpp"

namespace loopfield {
namespace {

struct BakedLoop {
    Grid grid;
    std::vector<Frame> frames;
    FlowLine line{{{0.5, 0.5, 0.2}, {0.55, 0.5, 1.0}, {0.5, 0.5, 1.8}}};
    std::string path;
};

// A K = 6 loop stored exactly (raw codec), with the provenance a staggered bake records.
BakedLoop make_loop(const std::string& dir) {
    BakedLoop b;
    b.grid.dims = {8, 8, 16};
    b.grid.voxel_size = 0.125;
    for (int k = 0; k < 6; ++k) b.frames.push_back(test::pattern_frame(b.grid, 0.5f * float(k)));
    EncodeOptions enc;
    enc.codec = Codec::raw;
    // The provenance exactly as a staggered bake writes it (4 blocks of 4 voxels along the line).
    BakeOptions bake = BakeOptions::paper();
    bake.schedule.loop = 6;
    bake.flowline = b.line;
    bake.blocks = 4;
    bake.block_size = 4;
    Sequence input;
    input.grid = b.grid;
    input.fps = 30.0;
    input.frames = b.frames;
    const SequenceSource source(input);
    const std::string provenance = to_json(provenance_of(BakePlan(b.grid, bake), source, "fire.npy"));
    b.path = dir + "/fire.lfld";
    encode_field(b.grid, 30.0, b.frames, enc, provenance)->save(b.path);
    return b;
}

TEST(CliExport, ExrFramesCarryTheLoopAndMatchTheAsset) {
    const std::string dir = test::scratch_dir("cli_exr");
    const BakedLoop b = make_loop(dir);
    std::string log;
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format exr --out " + dir + "/exr", &log)) << log;
    for (int k = 0; k < 6; ++k) {
        io::ExrFrameInfo info;
        const Frame f = io::read_exr_frame(dir + "/exr/fire.000" + std::to_string(k) + ".exr", {}, &info);
        EXPECT_EQ(info.grid, b.grid);
        EXPECT_EQ(info.meta.fps, 30.0);
        EXPECT_EQ(info.meta.loop_length, 6);
        EXPECT_EQ(info.meta.loop_frame, k);
        EXPECT_EQ(f, b.frames[std::size_t(k)]) << "frame " << k;
    }
    EXPECT_FALSE(std::filesystem::exists(dir + "/exr/fire.0006.exr"));
    // Half pixels and a cubic resample: 4 x 4 x 8 voxels of 0.25 over the same box.
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format exr --exr-pixel half --resample 4,4,8 --name r --out " +
                                   dir + "/half", &log))
        << log;
    io::ExrFrameInfo info;
    io::read_exr_frame(dir + "/half/r.0005.exr", {}, &info);
    EXPECT_EQ(info.pixel_type, io::ExrPixelType::half);
    EXPECT_EQ(info.grid.dims, glm::ivec3(4, 4, 8));
    EXPECT_EQ(info.grid.voxel_size, 0.25);
    EXPECT_NE(0, test::run_cli("export " + b.path + " --format exr --resample 4,4,4 --out " + dir + "/bad", &log));
    EXPECT_NE(log.find("not cubes"), std::string::npos) << log;
}

TEST(CliExport, EngineFormatsAndNpy) {
    const std::string dir = test::scratch_dir("cli_engine");
    const BakedLoop b = make_loop(dir);
    std::string log;
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format vf --out " + dir + "/vf", &log)) << log;
    EXPECT_EQ(io::read_vf(dir + "/vf/fire.0003.vf").frame, b.frames[3]);
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format fga --resample 4,4,4 --out " + dir + "/fga", &log)) << log;
    const io::BoxFrame fga = io::read_fga(dir + "/fga/fire.0002.fga");
    EXPECT_EQ(fga.dims, glm::ivec3(4, 4, 4));
    EXPECT_EQ(fga.bounds_max, b.grid.bounds_max());  // the box is kept, the voxels are not cubes
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format npy --out " + dir + "/npy", &log)) << log;
    const Sequence npy = io::read_npy(dir + "/npy/fire.npy");
    EXPECT_EQ(npy.frames, b.frames);
}

TEST(CliExport, GltfDebugSceneDrawsTheBakeFromItsProvenance) {
    const std::string dir = test::scratch_dir("cli_gltf");
    const BakedLoop b = make_loop(dir);
    std::string log;
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format gltf --streamlines 5 --out " + dir, &log)) << log;
    const FlowLine line = io::read_gltf_flowline(dir + "/fire.gltf", "flowline");
    ASSERT_EQ(line.points.size(), b.line.points.size());
    for (std::size_t i = 0; i < line.points.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(line.points[i][c], b.line.points[i][c], 1e-6);
    tinygltf::Model m;
    std::string err, warn;
    tinygltf::TinyGLTF loader;
    ASSERT_TRUE(loader.LoadASCIIFromFile(&m, &err, &warn, dir + "/fire.gltf")) << err;
    int blocks = 0, streams = 0;
    for (const tinygltf::Node& n : m.nodes) {
        blocks += n.name.rfind("block ", 0) == 0;
        streams += n.name.rfind("streamline ", 0) == 0;
    }
    EXPECT_EQ(blocks, 4);
    EXPECT_GE(streams, 1);
    EXPECT_LE(streams, 5);
}

TEST(CliExport, GltfSceneRefusesProvenanceTheBakeNeverWrites) {
    const std::string dir = test::scratch_dir("cli_gltf_provenance");
    Grid g;
    g.dims = {4, 4, 4};
    const std::vector<Frame> frames(2, Frame(g.voxel_count(), glm::vec3(0, 0, 1)));
    EncodeOptions enc;
    enc.codec = Codec::raw;
    const std::string line = "[[1, 1, 0.5], [1, 1, 3.5]]";
    const struct {
        const char* name;
        std::string provenance;
        const char* message;
    } cases[] = {
        {"points", R"({"flowline": {"points": )" + line + "}}", "provenance flowline is not a list"},
        {"nested", R"({"bake": {"flowline": )" + line + "}}", "holds no flow line"},
        {"count", R"({"flowline": )" + line + R"(, "blocks": 4, "block_size": 2})", "block_count is missing"},
        {"listed", R"({"flowline": )" + line + R"(, "block_count": 2, "block_size": 2, "blocks": [)" +
                       R"({"center": [1, 1, 1], "begin": [0, 0, 0], "end": [2, 2, 2]}]})",
         "not a list of the 2 blocks"},
        {"center", R"({"flowline": )" + line + R"(, "block_count": 1, "block_size": 2, "blocks": [)" +
                       R"({"begin": [0, 0, 0], "end": [2, 2, 2]}]})",
         "lacks center, begin or end"},
        {"voxel", R"({"flowline": )" + line + R"(, "block_count": 1, "block_size": 2, "blocks": [)" +
                      R"({"center": [1, 1, 1], "begin": [0, 0, 0.5], "end": [2, 2, 2]}]})",
         "block begin is not [i, j, k]"},
    };
    for (const auto& c : cases) {
        const std::string path = dir + "/" + c.name + ".lfld";
        encode_field(g, 24.0, frames, enc, c.provenance)->save(path);
        std::string log;
        EXPECT_NE(0, test::run_cli("export " + path + " --format gltf --out " + dir, &log)) << c.name;
        EXPECT_NE(log.find(std::string(c.name) + ".lfld: "), std::string::npos) << log;
        EXPECT_NE(log.find(c.message), std::string::npos) << c.name << ": " << log;
    }
}

// Streamlines of input frames at --time t follow frames floor(t) and floor(t) + 1 blended, clamped at the ends.
TEST(CliExport, GltfStreamlinesOfInputFramesBlendTheTwoFramesAroundTheTime) {
    const std::string dir = test::scratch_dir("cli_gltf_time");
    Sequence in;
    in.grid.dims = {8, 8, 16};
    in.grid.voxel_size = 0.125;
    for (const glm::vec3& v : {glm::vec3(0, 0, 1), glm::vec3(1, 0, 1), glm::vec3(-1, 0, 1)})
        in.frames.push_back(Frame(in.grid.voxel_count(), v));
    io::write_npy(dir + "/in.npy", in);
    io::write_gltf_flowline(dir + "/line.gltf", FlowLine{{{0.5, 0.5, 0.2}, {0.5, 0.5, 1.8}}});
    // --time -> the slope dx/dz of the (straight) streamline: frame 0 has 0, frame 1 has 1, frame 2 has -1.
    const std::pair<const char*, double> times[] = {{"0", 0.0}, {"0.5", 0.5}, {"1.5", 0.0}, {"1.75", -0.5},
                                                    {"2.5", -1.0}, {"-3", 0.0}};
    for (const auto& [time, slope] : times) {
        std::string log;
        ASSERT_EQ(0, test::run_cli("export " + dir + "/in.npy --voxel-size 0.125 --format gltf --streamlines 1 "
                                   "--flowline-file " + dir + "/line.gltf --time=" + time + " --out " + dir, &log))
            << log;
        const FlowLine s = io::read_gltf_flowline(dir + "/frame.gltf", "streamline 0");
        ASSERT_GE(s.points.size(), 2u) << "--time " << time;
        const glm::dvec3 d = s.points.back() - s.points.front();
        EXPECT_NEAR(d.y, 0.0, 1e-4) << "--time " << time;
        EXPECT_NEAR(d.x / d.z, slope, 1e-3) << "--time " << time;
    }
}

TEST(CliExport, GltfSceneOfARealBakeShowsItsBlocks) {
    const std::string dir = test::scratch_dir("cli_real_bake");
    Sequence in;
    in.grid.dims = {6, 6, 12};
    in.grid.voxel_size = 0.5;
    for (int f = 0; f < 8; ++f) in.frames.push_back(test::pattern_frame(in.grid, 0.3f * float(f)));
    io::write_npy(dir + "/in.npy", in);
    std::string log;
    ASSERT_EQ(0, test::run_cli("bake " + dir + "/in.npy --voxel-size 0.5 --out " + dir + "/loop.lfld --loop 4 --blocks 3 "
                               "--block-size 2 --flowline \"1.5,1.5,0.5 1.5,1.5,5.5\"", &log))
        << log;
    ASSERT_EQ(0, test::run_cli("export " + dir + "/loop.lfld --format gltf --glb --out " + dir, &log)) << log;
    EXPECT_NE(log.find("3 blocks"), std::string::npos) << log;
    const FlowLine line = io::read_gltf_flowline(dir + "/loop.glb", "flowline");
    ASSERT_EQ(line.points.size(), 2u);
    EXPECT_NEAR(line.points[1].z, 5.5, 1e-6);
    // The exported frames are the asset's decoded frames.
    ASSERT_EQ(0, test::run_cli("export " + dir + "/loop.lfld --format exr --out " + dir + "/exr", &log)) << log;
    const std::vector<Frame> decoded = Field::open(dir + "/loop.lfld")->decode_all();
    ASSERT_EQ(decoded.size(), 4u);
    for (int k = 0; k < 4; ++k)
        EXPECT_EQ(io::read_exr_frame(dir + "/exr/loop.000" + std::to_string(k) + ".exr"), decoded[std::size_t(k)]);
}

TEST(CliExport, ThreadsDecodeTheSameFrames) {
    const std::string dir = test::scratch_dir("cli_threads");
    const BakedLoop b = make_loop(dir);
    std::string log;
    for (const char* threads : {"1", "3", "0"}) {
        ASSERT_EQ(0, test::run_cli("export " + b.path + " --format npy --threads " + threads + " --out " + dir + "/t" +
                                       threads,
                                   &log))
            << log;
        EXPECT_EQ(io::read_npy(dir + "/t" + threads + "/fire.npy").frames, b.frames) << "--threads " << threads;
    }
}

TEST(CliExport, RefusalsNameTheFile) {
    const std::string dir = test::scratch_dir("cli_refuse");
    std::string log;
    EXPECT_NE(0, test::run_cli("export " + dir + "/absent.lfld --format exr --out " + dir, &log));
    EXPECT_NE(log.find("absent.lfld"), std::string::npos) << log;
    EXPECT_NE(0, test::run_cli("export " + dir + "/absent.npy --format gltf --flowline-file " + dir + "/line.gltf --out " +
                                   dir,
                               &log));
    EXPECT_NE(log.find("absent.npy"), std::string::npos) << log;
}

#ifdef LOOPFIELD_HAVE_OPENVDB
TEST(CliExport, VdbToleranceLeavesSmallVoxelsInactiveAndHalfStoresHalfFloats) {
    const std::string dir = test::scratch_dir("cli_vdb");
    const BakedLoop b = make_loop(dir);
    std::string log;
    const float tolerance = 0.6f;
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format vdb --vdb-tolerance 0.6 --out " + dir + "/tol", &log))
        << log;
    const io::VdbSequence tol = io::read_vdb_sequence(dir + "/tol/fire.%04d.vdb");
    EXPECT_FALSE(tol.report.half_float);
    EXPECT_EQ(tol.sequence.fps, 30.0);
    ASSERT_EQ(tol.sequence.frame_count(), 6);
    ASSERT_EQ(tol.sequence.grid.dims, b.grid.dims);  // the full domain, however sparse the files
    int inactive = 0, kept = 0;
    for (std::size_t k = 0; k < 6; ++k)
        for (std::size_t i = 0; i < b.frames[k].size(); ++i) {
            const glm::vec3 v = b.frames[k][i];
            const float m2 = v.x * v.x + v.y * v.y + v.z * v.z;
            if (std::abs(m2 - tolerance * tolerance) < 1e-4f) continue;  // too close to call
            const bool small = m2 <= tolerance * tolerance;
            ASSERT_EQ(tol.sequence.frames[k][i], small ? glm::vec3(0.0f) : v) << "frame " << k << " voxel " << i;
            (small ? inactive : kept) += 1;
        }
    EXPECT_GT(inactive, 100);  // the tolerance did something ...
    EXPECT_GT(kept, 100);      // ... and not everything

    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format vdb --vdb-half --out " + dir + "/half", &log)) << log;
    const io::VdbSequence half = io::read_vdb_sequence(dir + "/half/fire.%04d.vdb");
    EXPECT_TRUE(half.report.half_float);
    ASSERT_EQ(half.sequence.frame_count(), 6);
    bool rounded = false;
    for (std::size_t k = 0; k < 6; ++k)
        for (std::size_t i = 0; i < b.frames[k].size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const float in = b.frames[k][i][c], out = half.sequence.frames[k][i][c];
                ASSERT_NEAR(out, in, 1e-3f * std::max(1.0f, std::abs(in))) << "frame " << k << " voxel " << i;
                rounded = rounded || out != in;
            }
    EXPECT_TRUE(rounded);  // really 16-bit, not the exact floats
    // Without the options every voxel is stored exactly.
    ASSERT_EQ(0, test::run_cli("export " + b.path + " --format vdb --out " + dir + "/exact", &log)) << log;
    const io::VdbSequence exact = io::read_vdb_sequence(dir + "/exact/fire.%04d.vdb");
    EXPECT_EQ(exact.sequence.frames, b.frames);
    EXPECT_NE(0, test::run_cli("export " + b.path + " --format vdb --vdb-tolerance -1 --out " + dir + "/neg", &log));
    EXPECT_NE(log.find("--vdb-tolerance"), std::string::npos) << log;
}
#endif

TEST(CliExport, VdbOptionsAreRefusedForOtherFormats) {
    const std::string dir = test::scratch_dir("cli_vdb_options");
    const BakedLoop b = make_loop(dir);
    std::string log;
    EXPECT_NE(0, test::run_cli("export " + b.path + " --format exr --vdb-half --out " + dir + "/exr", &log));
    EXPECT_NE(log.find("--vdb-half applies to --format vdb only, not --format exr"), std::string::npos) << log;
    EXPECT_NE(0, test::run_cli("export " + b.path + " --format vf --vdb-tolerance 0.1 --out " + dir + "/vf", &log));
    EXPECT_NE(log.find("--vdb-tolerance applies to --format vdb only, not --format vf"), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(dir + "/vf"));  // refused before anything is written
}

}  // namespace
}  // namespace loopfield
