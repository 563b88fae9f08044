#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfVecAttribute.h>

#include "loopfield/io/exr.hpp"
#include "loopfield/io/frame_files.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

Grid grid_of(int nx, int ny, int nz) {
    Grid g;
    g.dims = {nx, ny, nz};
    g.origin = {-1.5, 0.25, 2.0};
    g.voxel_size = 0.125;
    return g;
}

// A plain atlas, written with OpenEXR itself: pixel (px, py) = (px, py, px + 1000 py), channels as named.
void write_plain_atlas(const std::string& path, int width, int height, std::vector<std::string> channels,
                       Imf::PixelType type = Imf::FLOAT) {
    Imf::Header header(width, height);
    std::vector<float> fpix(std::size_t(width) * std::size_t(height) * 3);
    std::vector<unsigned> upix(fpix.size());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::size_t i = (std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3;
            fpix[i] = float(x), fpix[i + 1] = float(y), fpix[i + 2] = float(x + 1000 * y);
            upix[i] = unsigned(x), upix[i + 1] = unsigned(y), upix[i + 2] = 0;
        }
    for (const std::string& c : channels) header.channels().insert(c, Imf::Channel(type));
    Imf::OutputFile file(path.c_str(), header);
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < channels.size(); ++c) {
        char* base = type == Imf::FLOAT ? reinterpret_cast<char*>(fpix.data() + c) : reinterpret_cast<char*>(upix.data() + c);
        fb.insert(channels[c], Imf::Slice(type, base, 12, 12 * std::size_t(width)));
    }
    file.setFrameBuffer(fb);
    file.writePixels(height);
}

TEST(Exr, FloatRoundTripIsExactAndCarriesGridAndLoop) {
    const std::string dir = test::scratch_dir("exr_float");
    const Grid g = grid_of(5, 4, 7);
    const Frame f = test::pattern_frame(g);
    const std::string path = dir + "/loop.0003.exr";
    io::write_exr_frame(path, g, f, {30.0, 60, 3});
    io::ExrFrameInfo info;
    const Frame back = io::read_exr_frame(path, {}, &info);
    EXPECT_TRUE(info.has_loopfield_attributes);
    EXPECT_EQ(info.grid, g);
    EXPECT_EQ(info.tiles_x, 3);  // ceil(sqrt(7))
    EXPECT_EQ(info.meta.fps, 30.0);
    EXPECT_EQ(info.meta.loop_length, 60);
    EXPECT_EQ(info.meta.loop_frame, 3);
    EXPECT_EQ(info.pixel_type, io::ExrPixelType::float32);
    ASSERT_EQ(back.size(), f.size());
    for (std::size_t i = 0; i < f.size(); ++i) EXPECT_EQ(back[i], f[i]) << "voxel " << i;
    EXPECT_EQ(test::temp_files_in(dir), 0);
}

// A damaged header is refused before OpenEXR allocates from it: an attribute's size, the chunk
// table a data window implies. The kept fuzz input claims 1.6 GB in an 855-byte file.
TEST(Exr, HeaderSizesTheFileCannotBackAreRefusedBeforeOpenExrReads) {
    const std::string dir = test::scratch_dir("exr_check");
    const Grid g = grid_of(5, 4, 7);
    const std::string path = dir + "/good.exr";
    io::write_exr_frame(path, g, test::pattern_frame(g), {30.0, 60, 3});
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto damaged = [&](const std::string& name, std::size_t at, std::int32_t value) {
        std::string b = bytes;
        std::memcpy(&b[at], &value, 4);
        const std::string p = dir + "/" + name;
        std::ofstream(p, std::ios::binary) << b;
        return p;
    };
    // The size field follows "loopfield.fps\0double\0".
    const std::string fps = std::string("loopfield.fps") + '\0' + "double" + '\0';
    const std::size_t size_at = bytes.find(fps) + fps.size();
    ASSERT_NE(bytes.find(fps), std::string::npos);
    test::expect_error([&] { io::read_exr_frame(damaged("attr.exr", size_at, 0x60000000)); },
                       {"attr.exr: is not a readable EXR file: ", "attribute 'loopfield.fps' (double) claims 1610612736 bytes"});
    test::expect_error([&] { io::read_exr_frame(damaged("neg.exr", size_at, -8)); }, {"claims -8 bytes"});
    // A data window of 2^30 lines needs a chunk table of 2^30 offsets: more than the file holds.
    const std::string window = std::string("dataWindow") + '\0' + "box2i" + '\0';
    const std::size_t window_at = bytes.find(window) + window.size() + 4;  // after its size
    ASSERT_NE(bytes.find(window), std::string::npos);
    test::expect_error([&] { io::read_exr_frame(damaged("window.exr", window_at + 12, 1 << 30)); },
                       {"need a table of", "offsets, more than the file holds"});
    const std::string kept = std::string(LOOPFIELD_SOURCE_DIR) + "/tests/fuzz/regressions/exr/openexr-attribute-size-1.6GiB.exr";
    test::expect_error([&] { io::read_exr_info(kept); }, {"claims 1651863396 bytes"});
    // A known type stated at another size: OpenEXR would read it at its own, and misread the rest.
    const std::string out_of_step =
        std::string(LOOPFIELD_SOURCE_DIR) + "/tests/fuzz/regressions/exr/attribute-type-size-mismatch-1.8GiB.exr";
    test::expect_error([&] { io::read_exr_info(out_of_step); }, {"attribute 'loopfield.dims' (v2i) is 12 bytes, not the 8 of its type"});
    // A data window 10.7 M pixels wide: OpenEXR's line buffers alone would take 1 GB.
    const std::string wide = std::string(LOOPFIELD_SOURCE_DIR) + "/tests/fuzz/regressions/exr/line-buffer-10M-pixels-wide.exr";
    test::expect_error([&] { io::read_exr_info(wide); }, {"a chunk of 1 lines of 10747907 pixels", "more than 8388608 (8 MiB)"});
}

TEST(Exr, AtlasLayoutIsSliceTilesRowMajorFromTopLeft) {
    const std::string dir = test::scratch_dir("exr_layout");
    const Grid g = grid_of(3, 2, 5);
    Frame f(g.voxel_count());
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 2; ++y)
            for (int x = 0; x < 3; ++x) f[g.index(x, y, z)] = {float(x), float(y), float(z)};
    const std::string path = dir + "/a.exr";
    io::ExrWriteOptions opt;
    opt.tiles_x = 2;
    opt.compression = io::ExrCompression::none;
    io::write_exr_frame(path, g, f, {}, opt);
    // Read the pixels with OpenEXR itself: 2 tiles per row, 3 tile rows, the sixth tile empty.
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    ASSERT_EQ(dw.max.x + 1, 6);
    ASSERT_EQ(dw.max.y + 1, 6);
    std::vector<float> px(6 * 6 * 3);
    Imf::FrameBuffer fb;
    const char* names[] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + c), 12, 72));
    file.setFrameBuffer(fb);
    file.readPixels(0, 5);
    auto at = [&](int x, int y, int c) { return px[std::size_t((y * 6 + x) * 3 + c)]; };
    // slice z = 3 is tile (1, 1): pixel (3 + x, 2 + y)
    EXPECT_EQ(at(3 + 2, 2 + 1, 0), 2.0f);
    EXPECT_EQ(at(3 + 2, 2 + 1, 1), 1.0f);
    EXPECT_EQ(at(3 + 2, 2 + 1, 2), 3.0f);
    // slice 4 is tile (0, 2); tile (1, 2) is past the last slice and zero
    EXPECT_EQ(at(0, 4, 2), 4.0f);
    EXPECT_EQ(at(4, 5, 2), 0.0f);
    EXPECT_EQ(file.header().typedAttribute<Imf::IntAttribute>("loopfield.tilesX").value(), 2);
    EXPECT_EQ(file.header().typedAttribute<Imf::V3iAttribute>("loopfield.dims").value(), Imath::V3i(3, 2, 5));
}

TEST(Exr, HalfRoundTripWithinHalfPrecisionAndRefusesOverflow) {
    const std::string dir = test::scratch_dir("exr_half");
    const Grid g = grid_of(4, 4, 4);
    const Frame f = test::pattern_frame(g);
    io::ExrWriteOptions opt;
    opt.pixel_type = io::ExrPixelType::half;
    for (io::ExrCompression c : {io::ExrCompression::none, io::ExrCompression::rle, io::ExrCompression::zips,
                                 io::ExrCompression::zip, io::ExrCompression::piz}) {
        opt.compression = c;
        io::write_exr_frame(dir + "/h.exr", g, f, {}, opt);
        io::ExrFrameInfo info;
        const Frame back = io::read_exr_frame(dir + "/h.exr", {}, &info);
        EXPECT_EQ(info.pixel_type, io::ExrPixelType::half);
        for (std::size_t i = 0; i < f.size(); ++i)
            for (int k = 0; k < 3; ++k) EXPECT_EQ(back[i][k], float(half(f[i][k])));
    }
    Frame big = f;
    big[7].y = 70000.0f;
    test::expect_error([&] { io::write_exr_frame(dir + "/big.exr", g, big, {}, opt); },
                       {"big.exr", "70000", "half-float range"});
    EXPECT_FALSE(std::filesystem::exists(dir + "/big.exr"));
    EXPECT_EQ(test::temp_files_in(dir), 0);
}

TEST(Exr, PlainAtlasNeedsStatedTilesAndMustDivide) {
    const std::string dir = test::scratch_dir("exr_plain");
    const std::string path = dir + "/plain.exr";
    write_plain_atlas(path, 12, 10, {"R", "G", "B"});  // 4 x 5 voxels per tile, 3 x 2 tiles
    test::expect_error([&] { io::read_exr_frame(path); }, {"plain.exr", "--tiles-x", "--slices"});
    io::ExrReadOptions opt;
    opt.tiles_x = 3;
    opt.slices = 5;
    opt.placement.voxel_size = 0.5;
    opt.fps = 12;
    io::ExrFrameInfo info;
    const Frame f = io::read_exr_frame(path, opt, &info);
    EXPECT_FALSE(info.has_loopfield_attributes);
    EXPECT_EQ(info.grid.dims, glm::ivec3(4, 5, 5));
    EXPECT_EQ(info.grid.voxel_size, 0.5);
    EXPECT_EQ(info.meta.fps, 12);
    // voxel (1, 2, 4): tile (1, 1) -> pixel (4 + 1, 5 + 2)
    EXPECT_EQ(f[info.grid.index(1, 2, 4)], glm::vec3(5, 7, 5 + 7000));
    opt.tiles_x = 5;  // 12 px do not divide into 5 tiles
    test::expect_error([&] { io::read_exr_frame(path, opt); }, {"plain.exr", "12 x 10", "does not divide", "5 x 1"});
    opt.tiles_x = 3;
    opt.slices = 9;  // 3 tile rows: 10 px do not divide
    test::expect_error([&] { io::read_exr_frame(path, opt); }, {"plain.exr", "does not divide"});
}

TEST(Exr, RefusesMissingAndIntegerChannelsAndNonExr) {
    const std::string dir = test::scratch_dir("exr_bad");
    io::ExrReadOptions opt;
    opt.tiles_x = 1;
    opt.slices = 1;
    write_plain_atlas(dir + "/rg.exr", 4, 4, {"R", "G", "A"});
    test::expect_error([&] { io::read_exr_frame(dir + "/rg.exr", opt); }, {"rg.exr", "no channel B", "A, G, R"});
    write_plain_atlas(dir + "/uint.exr", 4, 4, {"R", "G", "B"}, Imf::UINT);
    test::expect_error([&] { io::read_exr_frame(dir + "/uint.exr", opt); }, {"uint.exr", "unsigned int"});
    std::ofstream(dir + "/text.exr") << "not an image";
    test::expect_error([&] { io::read_exr_frame(dir + "/text.exr", opt); }, {"text.exr"});
    test::expect_error([&] { io::read_exr_frame(dir + "/absent.exr", opt); }, {"absent.exr"});
    // Our attributes contradicting the stated atlas.
    const Grid g = grid_of(2, 2, 4);
    io::write_exr_frame(dir + "/ours.exr", g, test::pattern_frame(g), {});
    opt.tiles_x = 1;
    opt.slices = 0;
    test::expect_error([&] { io::read_exr_frame(dir + "/ours.exr", opt); }, {"ours.exr", "2 tiles per row", "1 were stated"});
}

TEST(Exr, RefusesClaimedDimsWhoseAtlasOverflowsInt) {
    // Our attributes claiming 67108866 x 1 x 64 voxels in 32 tiles per row: the atlas width,
    // 2^31 + 64 pixels, overflows int before it is compared with the 4 x 4 pixels present.
    const std::string dir = test::scratch_dir("exr_huge_dims");
    const std::string path = dir + "/huge.exr";
    {
        Imf::Header header(4, 4);
        for (const char* c : {"R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
        header.insert("loopfield.dims", Imf::V3iAttribute(Imath::V3i(67108866, 1, 64)));
        header.insert("loopfield.tilesX", Imf::IntAttribute(32));
        std::vector<float> pixels(4 * 4 * 3, 0.0f);
        Imf::OutputFile file(path.c_str(), header);
        Imf::FrameBuffer fb;
        for (int c = 0; c < 3; ++c)
            fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(pixels.data() + c), 12, 48));
        file.setFrameBuffer(fb);
        file.writePixels(4);
    }
    test::expect_error([&] { io::read_exr_info(path, {}); }, {"huge.exr", "4 x 4 pixels", "needs 2147483712 x 2"});
}

TEST(Exr, WriterRefusesBadInput) {
    const std::string dir = test::scratch_dir("exr_write_bad");
    const Grid g = grid_of(2, 2, 3);
    Frame f = test::pattern_frame(g);
    io::ExrWriteOptions opt;
    opt.tiles_x = 4;
    test::expect_error([&] { io::write_exr_frame(dir + "/t.exr", g, f, {}, opt); }, {"t.exr", "tiles per row 4"});
    test::expect_error([&] { io::write_exr_frame(dir + "/k.exr", g, f, {24.0, 10, 10}); }, {"k.exr", "loop frame 10"});
    test::expect_error([&] { io::write_exr_frame(dir + "/s.exr", g, Frame(3), {}); }, {"s.exr"});
    f[2].x = std::nanf("");
    test::expect_error([&] { io::write_exr_frame(dir + "/n.exr", g, f, {}); }, {"n.exr", "nan"});
    EXPECT_EQ(test::temp_files_in(dir), 0);
}

TEST(Exr, SequenceReadsPatternAndRefusesGapsAndGridChanges) {
    const std::string dir = test::scratch_dir("exr_seq");
    const Grid g = grid_of(3, 3, 2);
    for (int i = 0; i < 4; ++i)
        io::write_exr_frame(io::frame_file_name(dir + "/s.%04d.exr", i + 5), g, test::pattern_frame(g, float(i)), {48.0});
    const Sequence seq = io::read_exr_sequence(dir + "/s.####.exr");
    ASSERT_EQ(seq.frame_count(), 4);
    EXPECT_EQ(seq.grid, g);
    EXPECT_EQ(seq.fps, 48.0);
    EXPECT_EQ(seq.frames[2], test::pattern_frame(g, 2.0f));
    EXPECT_EQ(io::read_exr_sequence(dir).frames[3], seq.frames[3]);

    Grid other = g;
    other.voxel_size = 0.25;
    io::write_exr_frame(dir + "/s.0009.exr", other, test::pattern_frame(other), {48.0});
    test::expect_error([&] { io::read_exr_sequence(dir + "/s.%04d.exr"); }, {"s.0009.exr", "differs from", "s.0005.exr"});
    std::filesystem::remove(dir + "/s.0009.exr");
    std::filesystem::remove(dir + "/s.0007.exr");
    test::expect_error([&] { io::read_exr_sequence(dir + "/s.%04d.exr"); }, {"frame 7 is missing", "s.0006.exr", "s.0008.exr"});
}

}  // namespace
}  // namespace loopfield

namespace loopfield {
namespace {

TEST(Exr, OpenSequenceChecksEveryHeaderUpFrontAndLoadsLazily) {
    const std::string dir = test::scratch_dir("exr_open");
    Grid g;
    g.dims = {4, 4, 3};
    for (int i = 0; i < 3; ++i) io::write_exr_frame(dir + "/f" + std::to_string(i) + ".exr", g, test::pattern_frame(g, float(i)), {12.0});
    auto source = io::open_exr_sequence(dir);
    EXPECT_EQ(source->frame_count(), 3);
    EXPECT_EQ(source->fps(), 12.0);
    std::filesystem::remove(dir + "/f0.exr");  // not read again until asked for
    EXPECT_EQ(*source->load(2), test::pattern_frame(g, 2.0f));
    test::expect_error([&] { source->load(0); }, {"f0.exr"});
    Grid other = g;
    other.dims = {4, 4, 2};
    io::write_exr_frame(dir + "/f0.exr", other, test::pattern_frame(other), {12.0});
    test::expect_error([&] { io::open_exr_sequence(dir); }, {"f1.exr", "differs from", "f0.exr"});
}

}  // namespace
}  // namespace loopfield
