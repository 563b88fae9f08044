// `loopfield preview`: the files, their sizes, and the GIFs' frame counts read back through giflib.
#include <cmath>
#include <filesystem>
#include <regex>

#include <gif_lib.h>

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

    // Across z, at a chosen layer and scale, without particles or an input.
    const std::string dir2 = test_tmp("preview-out-z");
    std::filesystem::remove_all(dir2);
    ASSERT_EQ(0, run_cli("preview " + asset + " --out " + dir2 + " --axis z --slice 3 --scale 5 --particles 0", &log)) << log;
    const GifInfo z = read_gif(dir2 + "/loop.gif");
    EXPECT_EQ(z.frames, K);
    EXPECT_EQ(z.width, 120);  // x across, 12 * 5 pixels, in a frame at least 120 wide for its label
    EXPECT_EQ(z.height, 8 * 5 + 22);
    EXPECT_FALSE(std::filesystem::exists(dir2 + "/particles.gif"));

    EXPECT_EQ(2, run_cli("preview " + asset + " --out " + dir2 + " --axis z --slice 16", &log));
    EXPECT_NE(log.find("--slice 16 is outside the grid: z has voxel layers 0..15"), std::string::npos) << log;
    EXPECT_EQ(2, run_cli("preview " + input + " --out " + dir2, &log));
    EXPECT_NE(log.find("is not an .lfld asset"), std::string::npos) << log;
    EXPECT_EQ(1, run_cli("preview " + test_tmp("no_such_preview.lfld") + " --out " + dir2, &log));
}
