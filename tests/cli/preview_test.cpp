// `loopfield preview`: the files, their sizes, and the GIFs' frame counts read back through giflib.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>

#include <gif_lib.h>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "loopfield/io/npy.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

// A rising column that sways with the frame, in a 12 x 8 x 16 grid, 14 frames.
std::string write_plume(const std::string& name) {
    Sequence in;
    in.grid.dims = {12, 8, 16};
    for (int f = 0; f < 14; ++f) {
        Frame frame(in.grid.voxel_count(), glm::vec3(0.0f));
        for (int z = 0; z < 16; ++z)
            for (int y = 2; y <= 5; ++y)
                for (int x = 3; x <= 8; ++x)
                    frame[in.grid.index(x, y, z)] =
                        glm::vec3(0.2f * std::sin(0.5f * float(f) + 0.3f * float(z)), 0.0f, 1.0f + 0.1f * float(x % 3));
        in.frames.push_back(frame);
    }
    const std::string path = test_tmp(name);
    io::write_npy(path, in);
    return path;
}

struct GifInfo {
    int frames = -1, width = 0, height = 0, delay = -1;
    bool loops = false;  // a NETSCAPE2.0 block
};

GifInfo read_gif(const std::string& path) {
    GifInfo info;
    int error = 0;
    GifFileType* gif = DGifOpenFileName(path.c_str(), &error);
    if (!gif) return info;
    if (DGifSlurp(gif) == GIF_OK) {
        info.frames = gif->ImageCount;
        info.width = gif->SWidth;
        info.height = gif->SHeight;
        GraphicsControlBlock gcb;
        if (gif->ImageCount > 0 && DGifSavedExtensionToGCB(gif, 0, &gcb) == GIF_OK) info.delay = gcb.DelayTime;
        const SavedImage& first = gif->SavedImages[0];
        for (int e = 0; e < first.ExtensionBlockCount; ++e) {
            const ExtensionBlock& b = first.ExtensionBlocks[e];
            if (b.Function == APPLICATION_EXT_FUNC_CODE && b.ByteCount == 11 &&
                std::string(reinterpret_cast<const char*>(b.Bytes), 11) == "NETSCAPE2.0")
                info.loops = true;
        }
        for (int i = 0; i < gif->ImageCount; ++i) {  // every frame covers the whole screen
            EXPECT_EQ(gif->SavedImages[i].ImageDesc.Width, info.width);
            EXPECT_EQ(gif->SavedImages[i].ImageDesc.Height, info.height);
        }
    }
    DGifCloseFile(gif, &error);
    return info;
}

// A PNG's width and height from its IHDR chunk.
std::pair<int, int> png_size(const std::string& path) {
    const std::string b = read_text(path);
    if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return {0, 0};
    auto be32 = [&](std::size_t at) {
        return int(static_cast<unsigned char>(b[at])) << 24 | int(static_cast<unsigned char>(b[at + 1])) << 16 |
               int(static_cast<unsigned char>(b[at + 2])) << 8 | int(static_cast<unsigned char>(b[at + 3]));
    };
    return {be32(16), be32(20)};
}

// The "  PATH  W x H[, N frames]" line `preview` prints for a file.
std::smatch file_line(const std::string& log, const std::string& path) {
    std::smatch m;
    const std::regex line("  " + std::regex_replace(path, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)") +
                          R"(  (\d+) x (\d+)(, (\d+) frames)?:)");
    std::regex_search(log, m, line);
    return m;
}

}  // namespace

TEST(CliPreview, WritesThePicturesWithTheirFrameCounts) {
    const std::string input = write_plume("preview_in.npy"), asset = test_tmp("preview.lfld");
    const std::string dir = test_tmp("preview-out");
    std::filesystem::remove_all(dir);
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 5 --blocks 4 --flowline auto --fps 25", &log)) << log;
    const int K = 5;
    ASSERT_EQ(0, run_cli("preview " + asset + " --out " + dir + " --particles 300 --times 3 --input " + input, &log)) << log;

    const std::string jumps = dir + "/jumps.png", slice = dir + "/slice.png", loop = dir + "/loop.gif",
                      particles = dir + "/particles.gif";
    for (const std::string& f : {jumps, slice, loop, particles}) EXPECT_TRUE(std::filesystem::exists(f)) << f << "\n" << log;
    EXPECT_EQ(png_size(jumps), std::make_pair(1100, 560));
    const std::smatch s = file_line(log, slice);
    ASSERT_FALSE(s.empty()) << log;
    EXPECT_EQ(png_size(slice), std::make_pair(std::stoi(s[1]), std::stoi(s[2])));

    // Default axis y: the slice is x across (12 voxels), z up (16): 16 pixels a voxel makes the long side 256.
    const GifInfo g = read_gif(loop);
    EXPECT_EQ(g.frames, K);
    EXPECT_EQ(g.width, 12 * 16);
    EXPECT_EQ(g.height, 16 * 16 + 22);  // the label strip on top
    EXPECT_TRUE(g.loops);
    EXPECT_EQ(g.delay, 4);  // 100 / 25 fps hundredths of a second
    const std::smatch l = file_line(log, loop);
    ASSERT_FALSE(l.empty()) << log;
    EXPECT_EQ(std::stoi(l[4]), K);

    const GifInfo p = read_gif(particles);
    EXPECT_EQ(p.frames, 2 * K);
    EXPECT_EQ(p.width, g.width);
    EXPECT_EQ(p.height, g.height);
    EXPECT_TRUE(p.loops);

    // The flame: three periods after one of warm-up, at least 256 pixels high (16 a voxel here), the
    // strip of the frames around its loop points, the comparison with the input's flame and the jerk plot.
    const GifInfo flame = read_gif(dir + "/flame.gif");
    EXPECT_EQ(flame.frames, 3 * K);
    EXPECT_EQ(flame.height, 16 * 16 + 22);
    EXPECT_EQ(flame.width, std::max(12 * 16, 160));
    EXPECT_TRUE(flame.loops);
    for (const char* f : {"flame-strip.png", "flames.png", "flame-jerk.png"}) {
        const std::smatch m = file_line(log, dir + "/" + f);
        ASSERT_FALSE(m.empty()) << f << "\n" << log;
        EXPECT_EQ(png_size(dir + "/" + f), std::make_pair(std::stoi(m[1]), std::stoi(m[2]))) << f;
    }
    EXPECT_NE(log.find("flame, over input"), std::string::npos) << log;
    EXPECT_NE(log.find("preview.lfld"), std::string::npos) << log;

    // Across z, at a chosen layer and scale, without particles or an input.
    const std::string dir2 = test_tmp("preview-out-z");
    std::filesystem::remove_all(dir2);
    ASSERT_EQ(0, run_cli("preview " + asset + " --out " + dir2 + " --axis z --slice 3 --scale 5 --particles 0 --no-flame", &log))
        << log;
    EXPECT_FALSE(std::filesystem::exists(dir2 + "/flame.gif"));
    const GifInfo z = read_gif(dir2 + "/loop.gif");
    EXPECT_EQ(z.frames, K);
    EXPECT_EQ(z.width, 120);  // x across, 12 * 5 pixels, in a frame at least 120 wide for its label
    EXPECT_EQ(z.height, 8 * 5 + 22);
    EXPECT_FALSE(std::filesystem::exists(dir2 + "/particles.gif"));

    EXPECT_EQ(2, run_cli("preview " + asset + " --out " + dir2 + " --axis z --slice 16", &log));
    EXPECT_NE(log.find("--slice 16 is outside the grid: z has voxel layers 0..15"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("preview " + test_tmp("no_such_preview.lfld") + " --out " + dir2, &log));
    EXPECT_EQ(2, run_cli("preview " + asset + " --out " + dir2 + " --flame-periods 0", &log));
    EXPECT_NE(log.find("--flame-periods"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("preview " + asset + " --out " + dir2 + " --emitter 100,100,100 --emitter-radius 0.5", &log));
    EXPECT_NE(log.find("holds no voxel centre"), std::string::npos) << log;
}

// A dense loop (looped frames, placed as the input options say) is drawn as an asset is: here the
// input's 14 frames played as a loop, with its flame.
TEST(CliPreview, DrawsADenseLoopWithItsFlame) {
    const std::string input = write_plume("preview_dense.npy"), dir = test_tmp("preview-dense");
    std::filesystem::remove_all(dir);
    std::string log;
    ASSERT_EQ(0, run_cli("preview " + input + " --out " + dir + " --particles 0 --flame-periods 1", &log)) << log;
    EXPECT_EQ(read_gif(dir + "/loop.gif").frames, 14);
    EXPECT_EQ(read_gif(dir + "/flame.gif").frames, 14);
    EXPECT_NE(log.find("(own median)"), std::string::npos) << log;
}

TEST(CliMetrics, FlameMeasuresTheLoopsFlameAgainstTheInputs) {
    const std::string input = write_plume("metrics_flame_in.npy"), asset = test_tmp("metrics_flame.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 5 --blocks 4 --flowline auto", &log)) << log;
    ASSERT_EQ(0, run_cli("metrics " + asset + " --input " + input + " --flame --json", &log)) << log;
    const nlohmann::json j = nlohmann::json::parse(log.substr(log.find('{')));
    for (const char* key : {"flame_jerk_prominence", "flame_worst_frame", "flame_seam_jerk", "flame_brightness_drift",
                            "flame_height_drift", "flame_jerk_median", "input_flame_jerk_median"}) {
        EXPECT_TRUE(j["flame"].contains(key)) << key;
        EXPECT_TRUE(j["input_flame"].contains(key)) << key;
    }
    EXPECT_EQ(j["input_flame"]["flame_jerk_median"], 1.0);
    EXPECT_EQ(j["flame"]["input_flame_jerk_median"], j["input_flame"]["input_flame_jerk_median"]);
    // Without --flame, no flame (it costs a simulation).
    ASSERT_EQ(0, run_cli("metrics " + asset + " --input " + input + " --json", &log)) << log;
    EXPECT_EQ(log.find("\"flame\""), std::string::npos) << log;
    // The input's flame warms up for K frames and needs 3 more.
    EXPECT_EQ(1, run_cli("metrics " + asset + " --input " + input + " --start 8 --flame", &log));
    EXPECT_NE(log.find("warms up for K = 5 frames and needs 3 more"), std::string::npos) << log;
}

TEST(CliInfo, SummarisesTheBakeAndLeavesTheWholeRecordToJson) {
    const std::string input = write_plume("info_summary_in.npy"), asset = test_tmp("info_summary.lfld");
    std::string log;
    ASSERT_EQ(0, run_cli("bake " + input + " --out " + asset + " --loop 5 --blocks 4 --flowline auto", &log)) << log;
    ASSERT_EQ(0, run_cli("info " + asset, &log)) << log;
    EXPECT_NE(log.find("schedule    staggered, K = 5, start 0, reads "), std::string::npos) << log;
    EXPECT_NE(log.find("blocks      4 of "), std::string::npos) << log;
    EXPECT_NE(log.find("along a flow line of "), std::string::npos) << log;
    EXPECT_NE(log.find("every block's box and phase: loopfield info " + asset + " --json"), std::string::npos) << log;
    EXPECT_EQ(log.find("\"blocks\""), std::string::npos) << "no raw JSON in the summary\n" << log;
    EXPECT_LT(log.size(), 2000u) << log;
    ASSERT_EQ(0, run_cli("info " + asset + " --json", &log)) << log;
    EXPECT_EQ(nlohmann::json::parse(log.substr(log.find('{')))["provenance"]["blocks"].size(), 4u);
}

TEST(CliPreview, AStillLoopGetsItsPicturesAndNoFlame) {
    Sequence still;
    still.grid.dims = {8, 8, 8};
    still.frames.assign(6, Frame(still.grid.voxel_count(), glm::vec3(0.0f)));
    const std::string loop = test_tmp("preview_still.npy"), dir = test_tmp("preview-still");
    io::write_npy(loop, still);
    std::filesystem::remove_all(dir);
    std::string log;
    ASSERT_EQ(0, run_cli("preview " + loop + " --out " + dir + " --particles 0", &log)) << log;
    EXPECT_NE(log.find("flame   none: flowline auto: the input frames hold no motion"), std::string::npos) << log;
    EXPECT_TRUE(std::filesystem::exists(dir + "/loop.gif"));
    EXPECT_FALSE(std::filesystem::exists(dir + "/flame.gif"));
}
