// The command-line tool end to end: bake a small .npy and check the values by hand.
#include <filesystem>

#include "loopfield/io/npy.hpp"
#ifdef LOOPFIELD_CLI_READS_VDB
#include "loopfield/io/vdb.hpp"
#endif
#include "cli_util.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {
// 12 frames of 2 x 2 x 8 voxels; frame f holds (f, z, 0) at every voxel of layer z. Each test
// writes its own copy: ctest runs the tests in parallel, in any order.
std::string write_tagged_input(const std::string& name) {
    Sequence in;
    in.grid.dims = {2, 2, 8};
    for (int f = 0; f < 12; ++f) {
        Frame frame(in.grid.voxel_count());
        for (int z = 0; z < 8; ++z)
            for (int i = 0; i < 4; ++i) frame[std::size_t(z * 4 + i)] = glm::vec3(float(f), float(z), 0.0f);
        in.frames.push_back(frame);
    }
    const std::string path = test_tmp(name);
    io::write_npy(path, in);
    return path;
}
}  // namespace

TEST(CliBake, StaggeredBakeMatchesHandComputedFrames) {
    const std::string input = write_tagged_input("cli_staggered_in.npy");
    // A line up the middle from z = 0.5 to 3.5 (world): 4 blocks at z = 0.5, 1.5, 2.5, 3.5, i.e. u_z = 0.5, 2.5, 4.5, 6.5.
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --voxel-size 0.5 --out " + test_tmp("cli_out.npy") +
                             " --loop 3 --blocks 4 --block-size 2 --fill zero --overlap average --seam-blend 0"
                             " --flowline \"0.5,0.5,0.5 0.5,0.5,3.5\"",
                         &log))
        << log;
    EXPECT_NE(log.find("needs 6 input frames"), std::string::npos) << log;
    const Sequence out = io::read_npy(test_tmp("cli_out.npy"));
    ASSERT_EQ(out.frame_count(), 3);
    // Block i, centre u_z = 2i + 0.5, b = 2: first voxel floor(2i + 0.5 - 0.5 + 0.5) = 2i, so it covers layers 2i and 2i+1.
    // It reads frame i + ((t - i) mod 3) — the paper's Fig. 3 table: t = 0 -> 0 3 3 3, t = 1 -> 1 1 4 4, t = 2 -> 2 2 2 5.
    const int table[3][4] = {{0, 3, 3, 3}, {1, 1, 4, 4}, {2, 2, 2, 5}};
    for (int t = 0; t < 3; ++t)
        for (int z = 0; z < 8; ++z) {
            const glm::vec3 v = out.frames[t][std::size_t(z * 4 + 3)];
            EXPECT_EQ(v, glm::vec3(float(table[t][z / 2]), float(z), 0.0f)) << "t " << t << " z " << z;
        }
}

TEST(CliBake, ErrorsNameTheProblem) {
    const std::string input = write_tagged_input("cli_errors_in.npy");
    std::string log;
    EXPECT_EQ(1, run_cli("bake " + test_tmp("nope.npy") + " --out " + test_tmp("x.npy") + " --schedule simple", &log));
    EXPECT_NE(log.find("nope.npy: cannot open for reading"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --loop 3", &log));
    EXPECT_NE(log.find("needs --flowline"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --loop 30 --schedule simple", &log));
    EXPECT_NE(log.find("the plan needs 30 input frames"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --flowline \"1,2 3,4,5\"", &log));
    EXPECT_NE(log.find("point '1,2' is not x,y,z"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule bounce", &log));
    EXPECT_NE(log.find("bounce"), std::string::npos) << log;
    // Exit codes: 1 for the data, 2 for the command line (unknown command or option, an option
    // that does not apply, a missing value).
    EXPECT_EQ(2, run_cli("bounce", &log));
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --no-such-option", &log));
    EXPECT_EQ(2, run_cli("bake " + input, &log));
    EXPECT_NE(log.find("--out is required"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule simple --flowline auto", &log));
    EXPECT_NE(log.find("apply to the staggered schedule, not --schedule simple"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.lfld") + " --schedule simple --codec raw --tolerance 0.01",
                         &log));
    EXPECT_NE(log.find("--tolerance applies to lossy codecs, not --codec raw"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.exr") + " --schedule simple", &log));
    EXPECT_EQ(2, run_cli("decode " + input + " --out " + test_tmp("x.exr"), &log));
    EXPECT_NE(log.find("must end in .npy"), std::string::npos) << log;
    EXPECT_EQ(0, run_cli("--version", &log));
    EXPECT_NE(log.find("loopfield "), std::string::npos) << log;
}

TEST(CliBake, PrintsWhatItChoseFromTheInput) {
    const std::string input = write_tagged_input("cli_choose_in.npy");
    // Frame f holds (f, z, 0): frames K apart differ by K everywhere, so the shortest K wins and
    // every start ties (the earliest wins).
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + test_tmp("cli_choose_out.npy") +
                             " --schedule simple --start auto --loop auto:3:5",
                         &log))
        << log;
    EXPECT_NE(log.find("chose   loop search: start 0, K = 3, the best of 27 (start, K) that fit"), std::string::npos)
        << log;
    EXPECT_NE(log.find("plan    simple, K = 3, start 0"), std::string::npos) << log;
    EXPECT_EQ(io::read_npy(test_tmp("cli_choose_out.npy")).frame_count(), 3);
    ASSERT_EQ(0, run_cli("bake " + input + " --voxel-size 0.5 --out " + test_tmp("cli_choose_out.npy") +
                             " --loop 3 --blocks 4 --block-size 2 --phase flow --placement adaptive"
                             " --flowline \"0.5,0.5,0.5 0.5,0.5,3.5\"",
                         &log))
        << log;
    EXPECT_NE(log.find("chose   phase flow: the flow takes"), std::string::npos) << log;
    EXPECT_NE(log.find("chose   placement adaptive"), std::string::npos) << log;
    EXPECT_NE(log.find("phase flow (last block at"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule simple --loop auto:5", &log));
    EXPECT_NE(log.find("--loop: 'auto:5' is not K or auto:MIN:MAX"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule simple --loop auto:5:4", &log));
    EXPECT_NE(log.find("--loop: '4' is not a whole number >= 5"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule simple --start soon", &log));
    EXPECT_NE(log.find("--start: 'soon' is not a whole number >= 0"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + test_tmp("x.npy") + " --schedule simple --phase spiral", &log));
    EXPECT_NE(log.find("phase: 'spiral' is not one of linear, flow"), std::string::npos) << log;
}

TEST(CliBake, InfoDescribesAnInputBeforeItIsBaked) {
    const std::string input = write_tagged_input("cli_info_in.npy");
    std::string log;
    ASSERT_EQ(0, run_cli("info " + input + " --voxel-size 0.5 --fps 30", &log)) << log;
    EXPECT_NE(log.find("grid        2 x 2 x 8 voxels, origin (0, 0, 0), voxel size 0.5"), std::string::npos) << log;
    EXPECT_NE(log.find("frames      12 at 30 fps (0.400 s)"), std::string::npos) << log;
    // Frame f holds (f, z, 0): speeds from 0 (frame 0, layer 0) to |(11, 7, 0)|.
    EXPECT_NE(log.find("speed       0 .. 13.04"), std::string::npos) << log;
    ASSERT_EQ(0, run_cli("info " + input + " --json", &log)) << log;
    EXPECT_NE(log.find("\"format\": \"npy\""), std::string::npos) << log;
    EXPECT_NE(log.find("\"frames\": 12"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("info " + input + " --verify", &log));
    EXPECT_NE(log.find("--verify applies to .lfld assets"), std::string::npos) << log;
}

TEST(CliBake, MetricsRanksTheSimpleLoopWorst) {
    const std::string input = write_tagged_input("cli_metrics_in.npy");
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + test_tmp("cli_simple.npy") + " --loop 4 --schedule simple"));
    std::string log;
    ASSERT_EQ(0, run_cli("metrics " + test_tmp("cli_simple.npy") + " --input " + input + " --used 4", &log)) << log;
    // The simple loop of a ramp jumps by 3 frames at once: seam ratio 3.
    EXPECT_NE(log.find("3.000"), std::string::npos) << log;
    // The same loop as a compressed asset (exact codec) measures the same.
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + test_tmp("cli_simple.lfld") + " --loop 4 --schedule simple --codec raw"));
    ASSERT_EQ(0, run_cli("metrics " + test_tmp("cli_simple.lfld") + " --input " + input + " --used 4", &log)) << log;
    EXPECT_NE(log.find("3.000"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("metrics " + test_tmp("cli_simple.npy") + " --input " + input + " --start 10 --used 4", &log));
    EXPECT_NE(log.find("selects input frames [10, 14); "), std::string::npos) << log;
}

TEST(CliBake, AutoFlowLineFollowsTheFlowAndSizesTheBlocks) {
    // A rising 3 x 3 column centred on voxel (5, 3) of a 12 x 8 x 16 grid, still air elsewhere.
    Sequence in;
    in.grid.dims = {12, 8, 16};
    for (int f = 0; f < 12; ++f) {
        Frame frame(in.grid.voxel_count(), glm::vec3(0.0f));
        for (int z = 0; z < 16; ++z)
            for (int y = 2; y <= 4; ++y)
                for (int x = 4; x <= 6; ++x) frame[in.grid.index(x, y, z)] = glm::vec3(0.0f, 0.0f, 1.0f + 0.01f * f);
        in.frames.push_back(frame);
    }
    const std::string input = test_tmp("cli_auto_in.npy");
    io::write_npy(input, in);
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + test_tmp("cli_auto.npy") + " --loop 4 --blocks 5 --flowline auto",
                         &log))
        << log;
    // The line runs up the column's centre (world x = 5.5, y = 3.5), from the first layer's centre to the last's;
    // the column fits in a square of radius 1, so b = ceil(2 * 1) + 1 = 3, raised to the minimum of 4.
    EXPECT_NE(log.find("flowline auto: 9 points from (5.5, 3.5, 0.5) to (5.5, 3.5, 15.5), blocks of 4 voxels"),
              std::string::npos)
        << log;
    // An explicit --block-size wins over the picked one.
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + test_tmp("cli_auto.npy") +
                             " --loop 4 --blocks 5 --flowline auto --block-size 6",
                         &log))
        << log;
    EXPECT_NE(log.find("5 blocks of 6 voxels"), std::string::npos) << log;
}

TEST(CliBake, InfoReportsTheFilesOwnFormatVersion) {
    const std::string input = write_tagged_input("cli_info_in.npy");
    const std::string asset = test_tmp("cli_info.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 3 --blocks 4 --block-size 2 --codec pred"
                                                               " --tolerance 0.01 --flowline \"0.5,0.5,0.5 0.5,0.5,3.5\"",
                         &log))
        << log;
    ASSERT_EQ(0, run_cli("info " + asset + " --json", &log)) << log;
    EXPECT_NE(log.find("\"format\": \"1.3\""), std::string::npos) << log;
    // A file written before format 1.3 says so (it is read all the same).
    ASSERT_EQ(0, run_cli("info " + std::string(LOOPFIELD_FIELD_TEST_DATA) + "/turbulent_v1_0.lfld --verify", &log)) << log;
    EXPECT_NE(log.find("format 1.0)"), std::string::npos) << log;
}

// --project with --project-faces: the asset says which faces, and metrics shows the divergence
// by place (a third table) at a small fraction of the input's; a word that names no condition is
// the command line's error.
TEST(CliBake, ProjectedBakeRecordsItsFacesAndMetricsShowsWhereTheDivergenceIs) {
    const std::string input = write_tagged_input("cli_project_in.npy");
    const std::string asset = test_tmp("cli_projected.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 4 --schedule simple --codec raw"
                             " --project --project-faces closed,closed,closed,closed,keep,open",
                         &log))
        << log;
    ASSERT_EQ(0, run_cli("info " + asset, &log)) << log;
    EXPECT_NE(log.find("projection  divergence-free frames, faces -x closed, +x closed, -y closed, +y closed, -z keep, +z open"),
              std::string::npos)
        << log;
    ASSERT_EQ(0, run_cli("metrics " + asset + " --input " + input + " --used 4", &log)) << log;
    EXPECT_NE(log.find("divergence, over input"), std::string::npos) << log;
    EXPECT_NE(log.find("interior"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + asset + " --loop 4 --schedule simple --project --project-faces shut",
                         &log));
    EXPECT_NE(log.find("face condition 'shut' is not keep, open or closed"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("bake " + input + " --out " + asset + " --loop 4 --schedule simple --project-faces open", &log));
    EXPECT_NE(log.find("--project-faces applies with --project"), std::string::npos) << log;
}

#ifdef LOOPFIELD_CLI_READS_VDB
namespace {
// 12 frames of 4 x 4 x 8 voxels as a VDB cache whose density at voxel v of frame f is f + v / 1000
// (and 0 at x = 0, where a Blender cache has no smoke); frame `without_density`, if any, has none.
std::string write_channel_cache(const std::string& name, int without_density = -1) {
    const std::string dir = test_tmp(name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    Grid g;
    g.dims = {4, 4, 8};
    g.voxel_size = 0.25;
    for (int f = 0; f < 12; ++f) {
        Frame velocity(g.voxel_count(), glm::vec3(float(f), 1.0f, 0.0f));
        ScalarFrame density(g.voxel_count());
        for (std::size_t v = 0; v < density.size(); ++v) density[v] = v % 4 == 0 ? 0.0f : float(f) + float(v) / 1000.0f;
        std::vector<io::VdbScalarGrid> scalars;
        if (f != without_density) scalars.push_back({"density", &density});
        io::write_vdb_frame(dir + "/cache_" + std::to_string(1000 + f) + ".vdb", g, velocity, {}, scalars);
    }
    return dir;
}
}  // namespace

TEST(CliBake, ChannelsLoopBesideTheVelocityIntoAVdbSequence) {
    const std::string cache = write_channel_cache("cli_channels_cache");
    const std::string vdb_out = test_tmp("cli_channels_loop"), asset = test_tmp("cli_channels.lfld");
    std::filesystem::remove_all(vdb_out);
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + cache + " --schedule simple --loop 4 --start 2 --channels density --out " + vdb_out +
                             "/ --out " + asset,
                         &log))
        << log;
    EXPECT_NE(log.find("wrote   4 files"), std::string::npos) << log;
    EXPECT_NE(log.find("(grids vel, density)"), std::string::npos) << log;
    EXPECT_TRUE(std::filesystem::exists(asset)) << "one bake writes every output";
    io::VdbFrameSource loop(vdb_out);
    ASSERT_EQ(loop.frame_count(), 4);
    const auto density = loop.scalar_channel("density");
    for (int t = 0; t < 4; ++t) {  // the simple loop copies frames start + t, the channel with them
        const ScalarFrame d = *density->load(t);
        for (std::size_t v = 0; v < d.size(); ++v)
            ASSERT_EQ(d[v], v % 4 == 0 ? 0.0f : float(2 + t) + float(v) / 1000.0f) << "t " << t << " voxel " << v;
        EXPECT_EQ((*loop.load(t))[0], glm::vec3(float(2 + t), 1.0f, 0.0f));
    }
    // The dry run counts the channels' memory and times their reading.
    ASSERT_EQ(0, run_cli("bake " + cache + " --schedule simple --loop 4 --start 2 --channels density --out " + vdb_out +
                             "/ --dry-run",
                         &log))
        << log;
    EXPECT_NE(log.find("input frames with density timed from frame 2"), std::string::npos) << log;
}

TEST(CliBake, AChannelThatFailsMidBakeLeavesNoOutput) {
    const std::string cache = write_channel_cache("cli_channels_gone_cache", 3);
    const std::string parent = test_tmp("cli_channels_gone"), vdb_out = parent + "/loop";
    std::filesystem::remove_all(parent);
    std::filesystem::create_directories(parent);
    std::string log;
    EXPECT_EQ(1, run_cli("bake " + cache + " --schedule simple --loop 4 --start 1 --channels density --out " + vdb_out + "/",
                         &log));
    EXPECT_NE(log.find("cache_1003.vdb: no grid named 'density' to loop; the file has vel"), std::string::npos) << log;
    std::vector<std::string> left;
    for (const auto& e : std::filesystem::recursive_directory_iterator(parent)) left.push_back(e.path().string());
    EXPECT_EQ(left, std::vector<std::string>{}) << "no output directory, no frame, no staging directory";
}
#endif
