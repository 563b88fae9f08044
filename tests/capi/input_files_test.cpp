// lf_sequence_open on the files engines and DCC tools write: OpenEXR slice-atlas sequences (by
// pattern and by directory), Unity .vf and Unreal .fga; frames and grids come back exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "loopfield_bake.h"
#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"

namespace {

namespace fs = std::filesystem;
using loopfield::Frame;
using loopfield::Grid;

Grid test_grid() {
    Grid g;
    g.dims = {6, 5, 7};
    g.origin = {-1.0, 0.5, 2.0};
    g.voxel_size = 0.25;
    return g;
}

Frame test_frame(const Grid& g, int f) {
    Frame frame(g.voxel_count());
    for (std::size_t i = 0; i < frame.size(); ++i)
        frame[i] = {std::sin(0.1f * float(i) + float(f)), 0.5f * float(f), std::cos(0.07f * float(i))};
    return frame;
}

fs::path write_sequence(const std::string& name, int frames) {
    const fs::path dir = fs::path(LOOPFIELD_TEST_TMP) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    loopfield::io::ExrFrameMeta meta;
    meta.fps = 30.0;
    for (int f = 0; f < frames; ++f) {
        char file[64];
        std::snprintf(file, sizeof file, "vel.%04d.exr", f);
        loopfield::io::write_exr_frame((dir / file).string(), test_grid(), test_frame(test_grid(), f), meta);
    }
    return dir;
}

std::vector<float> read_frame(lf_sequence s, int index, std::size_t floats) {
    std::vector<float> out(floats);
    EXPECT_EQ(lf_sequence_read_frame(s, index, out.data(), out.size()), LF_OK) << lf_last_error();
    return out;
}

TEST(CapiExrInput, PatternAndDirectoryReadBackExactly) {
    const fs::path dir = write_sequence("exr_pattern", 3);
    const Grid g = test_grid();
    for (const std::string input : {(dir / "vel.%04d.exr").string(), (dir / "vel.####.exr").string(), dir.string()}) {
        lf_input_options o;
        ASSERT_EQ(lf_input_options_default(&o), LF_OK);
        o.format = input == dir.string() ? "exr" : nullptr;  // a directory has no extension to go by
        lf_sequence s = nullptr;
        ASSERT_EQ(lf_sequence_open(LF_HEADER_VERSION, input.c_str(), &o, &s), LF_OK) << lf_last_error();
        int32_t n = 0;
        double fps = 0;
        lf_grid grid{};
        ASSERT_EQ(lf_sequence_get_frame_count(s, &n), LF_OK);
        ASSERT_EQ(lf_sequence_get_fps(s, &fps), LF_OK);
        ASSERT_EQ(lf_sequence_get_grid(s, &grid), LF_OK);
        EXPECT_EQ(n, 3);
        EXPECT_EQ(fps, 30.0);
        EXPECT_EQ(grid.dims[0], 6);
        EXPECT_EQ(grid.dims[2], 7);
        EXPECT_EQ(grid.origin[1], 0.5);
        EXPECT_EQ(grid.voxel_size, 0.25);
        for (int f = 0; f < 3; ++f) {
            const Frame expected = test_frame(g, f);
            const std::vector<float> got = read_frame(s, f, 3 * g.voxel_count());
            EXPECT_EQ(0, std::memcmp(got.data(), expected.data(), got.size() * sizeof(float))) << "frame " << f;
        }
        EXPECT_EQ(lf_sequence_release(s), LF_OK);
    }
}

TEST(CapiExrInput, RefusalsNameTheProblem) {
    const fs::path dir = write_sequence("exr_refusals", 1);
    lf_sequence s = nullptr;
    EXPECT_EQ(lf_sequence_open(LF_HEADER_VERSION, (dir / "missing.exr").string().c_str(), nullptr, &s), LF_ERROR_IO);
    lf_input_options o;
    lf_input_options_default(&o);
    o.format = "tiff";
    EXPECT_EQ(lf_sequence_open(LF_HEADER_VERSION, (dir / "vel.0000.exr").string().c_str(), &o, &s),
              LF_ERROR_INVALID_INPUT);
    EXPECT_NE(std::string(lf_last_error()).find("unknown input format 'tiff'"), std::string::npos);
    const fs::path garbage = dir / "garbage.exr";
    std::FILE* f = std::fopen(garbage.string().c_str(), "wb");
    std::fputs("not an exr", f);
    std::fclose(f);
    EXPECT_EQ(lf_sequence_open(LF_HEADER_VERSION, garbage.string().c_str(), nullptr, &s), LF_ERROR_INVALID_INPUT);
    EXPECT_NE(std::string(lf_last_error()).find("garbage.exr"), std::string::npos);
    EXPECT_EQ(s, nullptr);
}

}  // namespace

namespace {

// Unity's own .vf files (../shared/data/vf): one frame each, placed by the options.
TEST(CapiEngineInput, UnityVfFile) {
    const std::string path = std::string(LOOPFIELD_SHARED_DATA) + "/vf/Vortex01.vf";
    // A real file made by Unity, read in place: a clone without the shared data skips, never fails.
    if (!fs::is_directory(LOOPFIELD_SHARED_DATA))
        GTEST_SKIP() << "the shared data directory " << LOOPFIELD_SHARED_DATA << " is absent (LOOPFIELD_SHARED_DATA); "
                     << path << " not read";
    if (!fs::is_regular_file(path)) GTEST_SKIP() << path << " is absent from the shared data directory";
    lf_input_options o;
    lf_input_options_default(&o);
    o.voxel_size = 0.5;
    lf_sequence s = nullptr;
    ASSERT_EQ(lf_sequence_open(LF_HEADER_VERSION, path.c_str(), &o, &s), LF_OK) << lf_last_error();
    const loopfield::io::BoxFrame expected = loopfield::io::read_vf(path);
    lf_grid grid{};
    int32_t n = 0;
    ASSERT_EQ(lf_sequence_get_grid(s, &grid), LF_OK);
    ASSERT_EQ(lf_sequence_get_frame_count(s, &n), LF_OK);
    EXPECT_EQ(n, 1);
    EXPECT_EQ(grid.dims[0], expected.dims.x);
    EXPECT_EQ(grid.dims[2], expected.dims.z);
    EXPECT_EQ(grid.voxel_size, 0.5);
    const std::vector<float> got = read_frame(s, 0, 3 * expected.frame.size());
    EXPECT_EQ(0, std::memcmp(got.data(), expected.frame.data(), got.size() * sizeof(float)));
    EXPECT_EQ(lf_sequence_release(s), LF_OK);
}

// .fga sequences written by loopfield::io, by pattern: the grid comes from the files' box.
TEST(CapiEngineInput, UnrealFgaPattern) {
    const fs::path dir = fs::path(LOOPFIELD_TEST_TMP) / "fga_pattern";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Grid g = test_grid();
    for (int f = 0; f < 2; ++f)
        loopfield::io::write_fga((dir / ("wind." + std::to_string(f) + ".fga")).string(),
                                 loopfield::io::box_frame(g, test_frame(g, f)));
    lf_sequence s = nullptr;
    ASSERT_EQ(lf_sequence_open(LF_HEADER_VERSION, (dir / "wind.%d.fga").string().c_str(), nullptr, &s), LF_OK)
        << lf_last_error();
    lf_grid grid{};
    ASSERT_EQ(lf_sequence_get_grid(s, &grid), LF_OK);
    EXPECT_EQ(grid.dims[1], 5);
    EXPECT_NEAR(grid.voxel_size, 0.25, 1e-9);
    EXPECT_NEAR(grid.origin[2], 2.0, 1e-9);
    const std::vector<float> got = read_frame(s, 1, 3 * g.voxel_count());
    const Frame expected = test_frame(g, 1);
    EXPECT_EQ(0, std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)));
    EXPECT_EQ(lf_sequence_release(s), LF_OK);
}

}  // namespace
