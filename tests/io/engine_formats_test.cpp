#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <glm/common.hpp>

#include "loopfield/io/box_frame.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

std::string bytes_of(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

const char* const kUnityFiles[] = {"Channel01", "CurlNoise01", "PerlinNoise01", "Vortex01"};

/// Why a real file from the shared data directory (../shared/data beside the repository, made
/// by other tools) cannot be read, or "" when it can: a clone without it skips, never fails.
std::string shared_file_missing(const std::string& path) {
    const std::string dir = LOOPFIELD_SHARED_DATA;
    if (!std::filesystem::is_directory(dir))
        return "the shared data directory " + dir + " is absent (LOOPFIELD_SHARED_DATA); " + path + " not read";
    if (!std::filesystem::is_regular_file(path)) return path + " is absent from the shared data directory";
    return "";
}

TEST(Vf, RealUnityFilesReadAndRoundTripByteIdentical) {
    for (const char* name : kUnityFiles) {
        const std::string missing = shared_file_missing(std::string(LOOPFIELD_SHARED_DATA) + "/vf/" + name + ".vf");
        if (!missing.empty()) GTEST_SKIP() << missing;
    }
    const std::string dir = test::scratch_dir("vf_unity");
    for (const char* name : kUnityFiles) {
        SCOPED_TRACE(name);
        const std::string path = std::string(LOOPFIELD_SHARED_DATA) + "/vf/" + name + ".vf";
        const std::string original = bytes_of(path);
        ASSERT_EQ(original.size(), 10u + 12u * 32 * 32 * 32) << path;
        ASSERT_EQ(original.substr(0, 4), "VF_V");
        const io::BoxFrame f = io::read_vf(path);
        EXPECT_EQ(f.dims, glm::ivec3(32, 32, 32));
        ASSERT_EQ(f.frame.size(), 32u * 32 * 32);
        // The first voxel's vx is the float right after the header.
        float first;
        std::memcpy(&first, original.data() + 10, 4);
        EXPECT_EQ(f.frame[0].x, first);
        const std::string copy = dir + "/" + name + ".vf";
        io::write_vf(copy, f.dims, f.frame);
        EXPECT_TRUE(bytes_of(copy) == original) << "write -> read is not byte-identical";
    }
    EXPECT_EQ(test::temp_files_in(dir), 0);
}

TEST(Vf, NonCubicRoundTripKeepsXFastestOrder) {
    const std::string dir = test::scratch_dir("vf_rt");
    Grid g;
    g.dims = {5, 3, 2};
    const Frame f = test::pattern_frame(g);
    io::write_vf(dir + "/a.vf", g.dims, f);
    const std::string bytes = bytes_of(dir + "/a.vf");
    ASSERT_EQ(bytes.size(), 10u + 12u * 30);
    EXPECT_EQ(std::uint8_t(bytes[4]), 5);
    EXPECT_EQ(std::uint8_t(bytes[6]), 3);
    EXPECT_EQ(std::uint8_t(bytes[8]), 2);
    float v;
    std::memcpy(&v, bytes.data() + 10 + 12 * g.index(4, 1, 1) + 8, 4);  // vz of voxel (4, 1, 1)
    EXPECT_EQ(v, f[g.index(4, 1, 1)].z);
    const io::BoxFrame back = io::read_vf(dir + "/a.vf");
    EXPECT_EQ(back.dims, g.dims);
    EXPECT_EQ(back.frame, f);
}

TEST(Vf, Refusals) {
    const std::string dir = test::scratch_dir("vf_bad");
    // A good 32 x 32 x 32 file of our own (the size of Unity's samples), so that the refusals
    // need no file from the shared data directory.
    Grid g;
    g.dims = {32, 32, 32};
    io::write_vf(dir + "/good.vf", g.dims, test::pattern_frame(g));
    const std::string good = bytes_of(dir + "/good.vf");
    ASSERT_EQ(good.size(), 10u + 12u * 32 * 32 * 32);
    ASSERT_NO_THROW(io::read_vf(dir + "/good.vf"));
    write_bytes(dir + "/magic.vf", "VF_U" + good.substr(4));
    test::expect_error([&] { io::read_vf(dir + "/magic.vf"); }, {"magic.vf", "VF_V"});
    write_bytes(dir + "/short.vf", good.substr(0, good.size() - 1));
    test::expect_error([&] { io::read_vf(dir + "/short.vf"); }, {"short.vf", "393225 bytes", "393226"});
    write_bytes(dir + "/long.vf", good + "x");
    test::expect_error([&] { io::read_vf(dir + "/long.vf"); }, {"long.vf", "exactly 393226"});
    std::string zero = good;
    zero[6] = zero[7] = 0;
    write_bytes(dir + "/zero.vf", zero);
    test::expect_error([&] { io::read_vf(dir + "/zero.vf"); }, {"zero.vf", "axis of 0"});
    std::string nan = good;
    const float q = std::nanf("");
    std::memcpy(&nan[10 + 12 * (5 + 32 * 2) + 4], &q, 4);  // vy of voxel (5, 2, 0) of 32 x 32 x 32
    write_bytes(dir + "/nan.vf", nan);
    test::expect_error([&] { io::read_vf(dir + "/nan.vf"); }, {"nan.vf", "voxel (5, 2, 0) has vy = nan"});
    test::expect_error([&] { io::read_vf(dir + "/absent.vf"); }, {"absent.vf", "cannot open"});
    test::expect_error([&] { io::write_vf(dir + "/huge.vf", {65536, 1, 1}, Frame(65536)); },
                       {"huge.vf", "65536 x 1 x 1", "65535"});
    test::expect_error([&] { io::write_vf(dir + "/count.vf", {2, 2, 2}, Frame(7)); }, {"count.vf", "7 voxels"});
    EXPECT_FALSE(std::filesystem::exists(dir + "/huge.vf"));
}

TEST(Fga, RoundTripIsBitExactWithBoundsAndTrailingCommas) {
    const std::string dir = test::scratch_dir("fga_rt");
    Grid g;
    g.dims = {4, 3, 5};
    g.origin = {-0.1, 2.0 / 3.0, 1e-3};
    g.voxel_size = 0.7;
    Frame f = test::pattern_frame(g);
    f[3] = {1.0f / 3.0f, -1e-30f, 3.4e38f};
    const io::BoxFrame box = io::box_frame(g, f);
    io::write_fga(dir + "/a.fga", box);
    const std::string text = bytes_of(dir + "/a.fga");
    EXPECT_EQ(text.substr(0, 7), "4,3,5,\n");
    const io::BoxFrame back = io::read_fga(dir + "/a.fga");
    EXPECT_EQ(back.dims, box.dims);
    EXPECT_EQ(back.bounds_min, box.bounds_min);
    EXPECT_EQ(back.bounds_max, box.bounds_max);
    ASSERT_EQ(back.frame.size(), f.size());
    for (std::size_t i = 0; i < f.size(); ++i) EXPECT_EQ(back.frame[i], f[i]) << "voxel " << i;
    const Grid cubic = io::cubic_grid(back, "a.fga");
    EXPECT_EQ(cubic.dims, g.dims);
    EXPECT_NEAR(cubic.voxel_size, g.voxel_size, 1e-12);
    EXPECT_EQ(cubic.origin, g.origin);
}

TEST(Fga, ReadsUnrealStyleTextWithSpacesAndNoFinalComma) {
    const std::string dir = test::scratch_dir("fga_style");
    write_bytes(dir + "/u.fga", "2, 1, 1,\r\n-50.0, -50.0, -50.0,\r\n50.0, 0.0, 10.0,\r\n1.5, 2, -3,\r\n4e-2, 5, 6");
    const io::BoxFrame f = io::read_fga(dir + "/u.fga");
    EXPECT_EQ(f.dims, glm::ivec3(2, 1, 1));
    EXPECT_EQ(f.bounds_min, glm::dvec3(-50.0));
    EXPECT_EQ(f.bounds_max, glm::dvec3(50.0, 0.0, 10.0));
    EXPECT_EQ(f.frame[0], glm::vec3(1.5f, 2.0f, -3.0f));
    EXPECT_EQ(f.frame[1], glm::vec3(0.04f, 5.0f, 6.0f));
    test::expect_error([&] { io::cubic_grid(f, dir + "/u.fga"); }, {"u.fga", "not cubes"});
}

TEST(Fga, Refusals) {
    const std::string dir = test::scratch_dir("fga_bad");
    write_bytes(dir + "/num.fga", "1,1,1,0,0,0,1,1,1,0.5,abc,1,");
    test::expect_error([&] { io::read_fga(dir + "/num.fga"); }, {"num.fga", "value 11", "'abc'"});
    write_bytes(dir + "/few.fga", "1,1,2,0,0,0,1,1,1,0.5,1,1,");
    test::expect_error([&] { io::read_fga(dir + "/few.fga"); }, {"few.fga", "holds 3 velocity values", "needs 6"});
    write_bytes(dir + "/many.fga", "1,1,1,0,0,0,1,1,1,0.5,1,1,7,");
    test::expect_error([&] { io::read_fga(dir + "/many.fga"); }, {"many.fga", "more than the 3"});
    write_bytes(dir + "/size.fga", "1.5,1,1,0,0,0,1,1,1,0,0,0,");
    test::expect_error([&] { io::read_fga(dir + "/size.fga"); }, {"size.fga", "axis X", "positive integer"});
    write_bytes(dir + "/box.fga", "1,1,1,0,0,0,1,-1,1,0,0,0,");
    test::expect_error([&] { io::read_fga(dir + "/box.fga"); }, {"box.fga", "axis y"});
    write_bytes(dir + "/inf.fga", "1,1,1,0,0,0,1,1,1,0,inf,0,");
    test::expect_error([&] { io::read_fga(dir + "/inf.fga"); }, {"inf.fga", "not finite"});
    // Three short lines declaring 2^60 voxels: refused by counting the values, never allocated.
    write_bytes(dir + "/huge.fga", "1048576,1048576,1048576,\n0,0,0,\n1,1,1,\n0.5,1,1,\n");
    test::expect_error([&] { io::read_fga(dir + "/huge.fga"); },
                       {"huge.fga", "holds 3 velocity values", "1048576 x 1048576 x 1048576", "needs 3458764513820540928"});
    write_bytes(dir + "/nan.fga", "2,1,1,0,0,0,1,1,1,0,0,0,1,nan,0,");
    test::expect_error([&] { io::read_fga(dir + "/nan.fga"); }, {"nan.fga", "value 14", "not finite"});
    write_bytes(dir + "/empty.fga", "");
    test::expect_error([&] { io::read_fga(dir + "/empty.fga"); }, {"empty.fga", "sizes"});
    io::BoxFrame bad{{1, 1, 1}, glm::dvec3(0.0), glm::dvec3(0.0), Frame(1)};
    test::expect_error([&] { io::write_fga(dir + "/out.fga", bad); }, {"out.fga", "bounding box"});
    EXPECT_FALSE(std::filesystem::exists(dir + "/out.fga"));
}

TEST(Resample, TrilinearReproducesALinearFieldAndKeepsTheBox) {
    Grid g;
    g.dims = {6, 5, 4};
    g.origin = {1.0, -2.0, 0.5};
    g.voxel_size = 0.5;
    // v = a linear function of the world position: trilinear interpolation is exact for it.
    auto linear = [](const glm::dvec3& p) { return glm::vec3(float(p.x + 2 * p.y), float(-p.z), float(0.5 * p.x - p.y + p.z)); };
    Frame f(g.voxel_count());
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 6; ++x) f[g.index(x, y, z)] = linear(g.voxel_center(x, y, z));
    const io::BoxFrame r = io::resample_trilinear(g, f, {3, 9, 4});
    EXPECT_EQ(r.bounds_min, g.bounds_min());
    EXPECT_EQ(r.bounds_max, g.bounds_max());
    const glm::dvec3 edge = (r.bounds_max - r.bounds_min) / glm::dvec3(r.dims);
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 3; ++x) {
                glm::dvec3 p = r.bounds_min + (glm::dvec3(x, y, z) + 0.5) * edge;
                // Outside the voxel-centre box the sampler clamps to the border: compare at the clamped point.
                p = glm::clamp(p, g.voxel_center(0, 0, 0), g.voxel_center(5, 4, 3));
                const glm::vec3 want = linear(p);
                const glm::vec3 got = r.frame[std::size_t(x + 3 * (y + 9 * z))];
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-5) << x << "," << y << "," << z;
            }
    // Same size: the identity.
    EXPECT_EQ(io::resample_trilinear(g, f, g.dims).frame, f);
    test::expect_error([&] { io::resample_trilinear(g, f, {0, 1, 1}); }, {"0 x 1 x 1"});
    test::expect_error([&] { io::resample_trilinear(g, Frame(2), {1, 1, 1}); }, {"2 voxels"});
}

}  // namespace
}  // namespace loopfield

#include "loopfield/io/file_source.hpp"

namespace loopfield {
namespace {

TEST(FileFrameSource, VfSequenceLoadsOnDemandAndChecksEachFile) {
    const std::string dir = test::scratch_dir("vf_seq");
    Grid place;
    place.origin = {1, 2, 3};
    place.voxel_size = 0.5;
    Grid g = place;
    g.dims = {3, 2, 2};
    for (int i = 0; i < 3; ++i) io::write_vf(dir + "/w." + std::to_string(i) + ".vf", g.dims, test::pattern_frame(g, float(i)));
    auto source = io::open_vf_sequence(dir + "/w.%d.vf", place, 30.0);
    EXPECT_EQ(source->frame_count(), 3);
    EXPECT_EQ(source->grid(), g);
    EXPECT_EQ(source->fps(), 30.0);
    EXPECT_EQ(*source->load(2), test::pattern_frame(g, 2.0f));
    // A file replaced after opening by one of another size is refused when loaded, naming it.
    Grid other = g;
    other.dims = {2, 2, 2};
    io::write_vf(dir + "/w.1.vf", other.dims, test::pattern_frame(other));
    test::expect_error([&] { source->load(1); }, {"w.1.vf", "differs from", "w.0.vf"});
    test::expect_error([&] { source->load(3); }, {"frame 3 is outside [0, 3)"});
    std::filesystem::remove(dir + "/w.2.vf");
    test::expect_error([&] { source->load(2); }, {"w.2.vf", "cannot open"});
    test::expect_error([&] { io::read_all(*source); }, {"w.1.vf"});
}

TEST(FileFrameSource, FgaSequenceTakesItsGridFromTheFiles) {
    const std::string dir = test::scratch_dir("fga_seq");
    Grid g;
    g.dims = {2, 3, 4};
    g.origin = {-1, 0, 0.5};
    g.voxel_size = 0.25;
    for (int i = 0; i < 2; ++i) io::write_fga(dir + "/u" + std::to_string(i) + ".fga", io::box_frame(g, test::pattern_frame(g, float(i))));
    const Sequence seq = io::read_all(*io::open_fga_sequence(dir, 24.0));
    ASSERT_EQ(seq.frame_count(), 2);
    EXPECT_EQ(seq.grid.dims, g.dims);
    EXPECT_EQ(seq.grid.origin, g.origin);
    EXPECT_NEAR(seq.grid.voxel_size, 0.25, 1e-15);
    EXPECT_EQ(seq.frames[1], test::pattern_frame(g, 1.0f));
}

}  // namespace
}  // namespace loopfield
