// Usage mistakes exit 2 (the command line was refused) naming the option and the value; values only
// the data rules out exit 1.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_util.hpp"
#include "loopfield/io/npy.hpp"

using namespace loopfield;

namespace {

// 12 frames of 2 x 2 x 8 voxels, frame f holding (f, 1, 0) everywhere.
std::string write_input(const std::string& name) {
    Sequence in;
    in.grid.dims = {2, 2, 8};
    for (int f = 0; f < 12; ++f) in.frames.emplace_back(in.grid.voxel_count(), glm::vec3(float(f), 1.0f, 0.0f));
    const std::string path = test_tmp(name);
    io::write_npy(path, in);
    return path;
}

// A K = 3 simple loop baked from write_input's frames.
std::string bake_asset(const std::string& name) {
    const std::string input = write_input(name + ".npy"), asset = test_tmp(name + ".lfld");
    std::string log;
    EXPECT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 3 --schedule simple", &log)) << log;
    return asset;
}

struct Refusal {
    std::string args;
    std::string message;  // what stderr must hold: the option and the value
};

void expect_refusals(int exit_code, const std::vector<Refusal>& refusals) {
    for (const Refusal& r : refusals) {
        std::string log;
        EXPECT_EQ(exit_code, run_cli(r.args, &log)) << r.args << "\n" << log;
        EXPECT_NE(log.find(r.message), std::string::npos) << r.args << "\n" << log;
    }
}

}  // namespace

TEST(CliUsage, BakeValuesOutsideTheirRangeAreUsageErrors) {
    const std::string input = write_input("usage_bake.npy");
    const std::string simple = "bake " + input + " --out " + test_tmp("usage.lfld") + " --loop 3 --schedule simple";
    const std::string staggered = "bake " + input + " --out " + test_tmp("usage.npy") + " --loop 3 --flowline auto";
    expect_refusals(2, {
        {simple + " --codec mp3", "--codec: unknown codec 'mp3'; valid codecs: raw, half, quant8, quant16, zfp3d, zfp4d, pred"},
        {simple + " --tolerance 2", "--tolerance: 2 is not a number in (0, 1)"},
        {simple + " --tolerance 0", "--tolerance: 0 is not a number in (0, 1)"},
        {simple + " --threads -3", "--threads: -3 is not a whole number >= 0"},
        {staggered + " --blocks 0", "--blocks: 0 is not a whole number >= 1"},
        {staggered + " --block-size 0", "--block-size: 0 is not a whole number >= 1"},
        {staggered + " --seam-blend -5", "--seam-blend: -5 is not a whole number >= 0"},
        {staggered + " --seam-blend 4", "bake: --seam-blend 4 is longer than the loop (K = 3)"},
        {"bake " + input + " --out " + test_tmp("usage.npy") + " --schedule crossfade --loop auto:3:4 --blend 5",
         "bake: --blend 5 is longer than the loop (K at most 4)"},
        {simple + " --blend 0", "--blend: 0 is not a whole number >= 1"},
        {"bake " + input + " --out \"\" --loop 3 --schedule simple", "bake: --out is empty; give a path ending in .lfld, .npy or /"},
        {simple + " --flowline-node line", "bake: --flowline-node applies to --flowline-file"},
        {simple + " --voxel-size 0", "--voxel-size: 0 is not a number > 0"},
        {simple + " --fps -24", "--fps: -24 is not a number > 0"},
        {simple + " --origin nan,0,0", "--origin: nan is not a finite number"},
        // An option of another schedule is refused, not ignored.
        {simple + " --blocks 4", "bake: --blocks applies to the staggered schedule, not --schedule simple"},
        {simple + " --fill zero", "bake: --fill applies to the staggered schedule, not --schedule simple"},
        {simple + " --no-keep-variance", "bake: --keep-variance applies to the staggered schedule, not --schedule simple"},
        {staggered + " --blend 2", "bake: --blend applies to the crossfade schedule, not --schedule staggered"},
    });
    // --help shows the allowed values.
    std::string help;
    ASSERT_EQ(0, run_cli("bake --help", &help));
    EXPECT_NE(help.find("--threads INT:>= 0"), std::string::npos) << help;
    EXPECT_NE(help.find("--tolerance FLOAT:in (0, 1)"), std::string::npos) << help;
    EXPECT_NE(help.find("{raw, half, quant8, quant16, zfp3d, zfp4d, pred}"), std::string::npos) << help;
    EXPECT_NE(help.find("Examples:"), std::string::npos) << help;
}

TEST(CliUsage, ValuesOnlyTheDataRulesOutStayDataErrors) {
    const std::string input = write_input("usage_data.npy");
    const std::string bake = "bake " + input + " --out " + test_tmp("usage_data.lfld");
    expect_refusals(1, {
        // 40 blocks one frame apart need 42 frames; the input has 12.
        {bake + " --loop 3 --blocks 40 --step 1 --seam-blend 0 --flowline \"0.5,0.5,0.5 0.5,0.5,7.5\"",
         "the plan needs 42 input frames (start 0 + span 42), the input has 12"},
        {bake + " --loop 3 --flowline \"40,40,40 50,50,50\"", "lie outside the grid"},
        {bake + " --loop 30 --schedule simple", "the plan needs 30 input frames"},
    });
}

TEST(CliUsage, OtherCommandsRefuseTheirValuesAsUsageErrors) {
    const std::string asset = bake_asset("usage_asset");
    const std::string out = test_tmp("usage_out");
    expect_refusals(2, {
        {"decode " + asset + " --out " + test_tmp("usage_decoded.npy") + " --threads -3",
         "--threads: -3 is not a whole number >= 0"},
        {"decode " + test_tmp("usage_asset.npy") + " --out " + test_tmp("usage_decoded.npy"),
         "decode: " + test_tmp("usage_asset.npy") + " is not an .lfld asset"},
        {"preview " + asset + " --out " + out + " --threads -3", "--threads: -3 is not a whole number >= 0"},
        {"preview " + asset + " --out " + out + " --times 0", "--times: 0 is not a whole number >= 1"},
        {"preview " + asset + " --out " + out + " --particles -1", "--particles: -1 is not a whole number >= 0"},
        {"sample " + asset + " --t nan --points 0.5,0.5,1", "--t: nan is not a finite number"},
        {"export " + asset + " --format vdb --out " + out + " --threads -3", "--threads: -3 is not a whole number >= 0"},
        {"export " + asset + " --format exr --vdb-half --out " + out,
         "export: --vdb-half applies to --format vdb only, not --format exr"},
        {"export " + asset + " --format vf --exr-pixel half --out " + out,
         "export: --exr-pixel applies to --format exr only, not --format vf"},
        {"export " + asset + " --format npy --streamlines 4 --out " + out,
         "export: --streamlines applies to --format gltf only, not --format npy"},
        {"export " + asset + " --format gltf --resample 4,4,4 --out " + out,
         "export: --resample does not apply to --format gltf"},
        {"export " + asset + " --format gltf --blocks 4 --out " + out,
         "export: --flowline-node, --blocks and --block-size apply to --flowline-file"},
        {"export " + test_tmp("usage_asset.npy") + " --format gltf --out " + out,
         "export: --format gltf from input frames needs --flowline-file"},
        {"export " + asset + " --format vdb --vdb-tolerance -1 --out " + out, "--vdb-tolerance: -1 is not a number >= 0"},
        {"metrics " + asset + " --input " + asset + " --threads -1", "--threads: -1 is not a whole number >= 0"},
        {"demo --threads -3", "--threads: -3 is not a whole number >= 0"},
        {"baek " + asset, "unknown command 'baek' (commands: bake, decode, demo, export, info, metrics, preview, sample;"},
    });
    EXPECT_FALSE(std::filesystem::exists(out));  // every refusal comes before anything is written
}

TEST(CliUsage, EveryCommandsHelpKeepsItsExamples) {
    for (const char* command : {"bake", "decode", "export", "info", "preview", "sample"}) {
        std::string help;
        ASSERT_EQ(0, run_cli(std::string(command) + " --help", &help)) << command;
        EXPECT_NE(help.find("Example"), std::string::npos) << command << "\n" << help;
        EXPECT_NE(help.find(std::string("loopfield ") + command), std::string::npos) << command << "\n" << help;
    }
}
