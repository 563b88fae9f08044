// `loopfield info` on a VDB cache: every grid of its first file, the velocity marked.
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "loopfield/io/npy.hpp"

using namespace loopfield;
using json = nlohmann::json;

#ifdef LOOPFIELD_CLI_READS_VDB
TEST(CliInfo, VdbCacheListsEveryGridAndMarksTheVelocity) {
    const std::string fire = std::string(LOOPFIELD_SHARED_DATA) + "/vdb/blender-fire";
    if (!std::filesystem::exists(fire + "/fluid_data_0088.vdb")) GTEST_SKIP() << "Blender fire cache not found in " << fire;
    std::string log;
    ASSERT_EQ(0, run_cli("info " + fire + " --fill-gaps", &log)) << log;
    EXPECT_NE(log.find("grids       5 in fluid_data_0088.vdb (* the one read as the velocity)"), std::string::npos) << log;
    EXPECT_NE(log.find("* velocity     vec3s, staggered, 28384 active voxels, box [1, 1, 7] -> [44, 15, 59] (44 x 15 x 53)"),
              std::string::npos)
        << log;
    EXPECT_NE(log.find("  density      float, fog volume, 28384 active voxels"), std::string::npos) << log;

    std::string out, err;
    ASSERT_EQ(0, run_cli_split("info " + fire + " --fill-gaps --json", &out, &err)) << err;
    const json j = json::parse(out);
    ASSERT_EQ(j["vdb"]["grids"].size(), 5u) << out;
    EXPECT_EQ(j["vdb"]["file"], fire + "/fluid_data_0088.vdb");
    int velocity_grids = 0;
    for (const json& g : j["vdb"]["grids"]) {
        if (!g["velocity"].get<bool>()) continue;
        ++velocity_grids;
        EXPECT_EQ(g["name"], "velocity");
        EXPECT_EQ(g["value_type"], "vec3s");
        EXPECT_EQ(g["class"], "staggered");
        EXPECT_EQ(g["active_voxels"], 28384);
        EXPECT_EQ(g["active_box"]["min"], json::array({1, 1, 7}));
        EXPECT_EQ(g["active_box"]["max"], json::array({44, 15, 59}));
    }
    EXPECT_EQ(velocity_grids, 1);
    // --grid picks another velocity grid; a scalar one is refused, so the mark follows the reader.
    EXPECT_EQ(1, run_cli("info " + fire + " --fill-gaps --grid density", &log));
    EXPECT_NE(log.find("grid 'density' holds float values"), std::string::npos) << log;
}

TEST(CliInfo, ExportedVdbReadsBackOnTheSameGrid) {
    Sequence in;
    in.grid.dims = {2, 3, 4};
    in.grid.voxel_size = 0.02;  // the voxel size whose transform gave an origin of 1.7e-18
    for (int f = 0; f < 3; ++f) in.frames.emplace_back(in.grid.voxel_count(), glm::vec3(1.0f, float(f), 0.0f));
    const std::string npy = test_tmp("info_vdb_in.npy"), dir = test_tmp("info_vdb");
    io::write_npy(npy, in);
    std::filesystem::remove_all(dir);
    std::string log;
    ASSERT_EQ(0, run_cli("export " + npy + " --voxel-size 0.02 --format vdb --out " + dir, &log)) << log;
    std::string out, err;
    ASSERT_EQ(0, run_cli_split("info " + dir + " --json", &out, &err)) << err;
    const json j = json::parse(out);
    EXPECT_EQ(j["origin"], json::array({0.0, 0.0, 0.0})) << out;
    EXPECT_EQ(j["voxel_size"], 0.02) << out;
    ASSERT_EQ(j["vdb"]["grids"].size(), 1u) << out;
    EXPECT_EQ(j["vdb"]["grids"][0]["name"], "vel");
    EXPECT_EQ(j["vdb"]["grids"][0]["active_voxels"], 24);
    EXPECT_TRUE(j["vdb"]["grids"][0]["velocity"].get<bool>());
    // Other inputs carry no "vdb" key.
    ASSERT_EQ(0, run_cli_split("info " + npy + " --json", &out, &err)) << err;
    EXPECT_FALSE(json::parse(out).contains("vdb")) << out;
}
#endif
