#include <fstream>

#include "loopfield/io/frame_files.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

void touch(const std::string& path) { std::ofstream(path) << "x"; }

TEST(FrameFiles, PrintfPatternFindsOnlyMatchingPaddingInOrder) {
    const std::string dir = test::scratch_dir("ff_printf");
    for (int i : {3, 1, 2}) touch(io::frame_file_name(dir + "/f.%04d.exr", i));
    touch(dir + "/f.12.exr");    // other padding: not this pattern's file
    touch(dir + "/g.0004.exr");  // other prefix
    const auto files = io::find_frame_files(dir + "/f.%04d.exr", "exr");
    ASSERT_EQ(files.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(files[std::size_t(i)].number, i + 1);
        EXPECT_EQ(files[std::size_t(i)].path, dir + "/f.000" + std::to_string(i + 1) + ".exr");
    }
}

TEST(FrameFiles, HashPatternAndDirectoryAgree) {
    const std::string dir = test::scratch_dir("ff_hash");
    for (int i = 10; i < 13; ++i) touch(io::frame_file_name(dir + "/v_###.vf", i));
    touch(dir + "/notes.txt");
    const auto by_hash = io::find_frame_files(dir + "/v_###.vf", "vf");
    const auto by_dir = io::find_frame_files(dir, "VF");
    ASSERT_EQ(by_hash.size(), 3u);
    ASSERT_EQ(by_dir.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(by_hash[i].number, 10 + long(i));
        EXPECT_EQ(by_dir[i].number, by_hash[i].number);
    }
    EXPECT_EQ(io::frame_file_name("a/b.####.exr", 7), "a/b.0007.exr");
    EXPECT_EQ(io::frame_file_name("b.%d.exr", 12345), "b.12345.exr");
}

TEST(FrameFiles, RefusesGapsDuplicatesAndNothing) {
    const std::string dir = test::scratch_dir("ff_gap");
    touch(dir + "/f.0012.exr");
    touch(dir + "/f.0014.exr");
    test::expect_error([&] { io::find_frame_files(dir + "/f.%04d.exr", "exr"); },
                       {"frame 13 is missing", "f.0012.exr", "f.0014.exr"});
    test::expect_error([&] { io::find_frame_files(dir, "exr"); }, {"gap", "frame 13"});
    touch(dir + "/g.13.exr");  // same number 13 once the gap is filled differently
    touch(dir + "/f.0013.exr");
    test::expect_error([&] { io::find_frame_files(dir, "exr"); }, {"both carry frame number 13"});
    test::expect_error([&] { io::find_frame_files(dir + "/none.%04d.exr", "exr"); }, {"none.%04d.exr", "no files match"});
    test::expect_error([&] { io::find_frame_files(dir + "/missing.exr", "exr"); }, {"missing.exr", "does not exist"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%4d.exr", "exr"); }, {"%04d"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%04d.%04d.exr", "exr"); }, {"more than one"});
}

TEST(FrameFiles, SingleFileIsFrameZero) {
    const std::string dir = test::scratch_dir("ff_single");
    touch(dir + "/one.exr");
    const auto files = io::find_frame_files(dir + "/one.exr", "exr");
    ASSERT_EQ(files.size(), 1u);
    EXPECT_EQ(files[0].path, dir + "/one.exr");
    EXPECT_FALSE(io::is_frame_pattern(dir + "/one.exr"));
    EXPECT_TRUE(io::is_frame_pattern("one.##.exr"));
}

}  // namespace
}  // namespace loopfield
