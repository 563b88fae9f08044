#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

TEST(FrameFiles, RemoveFramesFromRemovesOnlyTheSequencesFramesPastCount) {
    const std::string dir = test::scratch_dir("ff_remove");
    for (int i = 0; i < 6; ++i) touch(io::frame_file_name(dir + "/loop.%04d.vf", i));
    for (const char* other : {"loop.0004.fga", "lo.0009.vf", "loop.4a.vf", "loop..vf", "notes.txt"}) touch(dir + "/" + other);
    io::remove_frames_from(dir, "loop", "vf", 3);
    std::vector<std::string> left;
    for (const auto& e : std::filesystem::directory_iterator(dir)) left.push_back(e.path().filename().string());
    std::sort(left.begin(), left.end());
    EXPECT_EQ(left, (std::vector<std::string>{"lo.0009.vf", "loop..vf", "loop.0000.vf", "loop.0001.vf", "loop.0002.vf",
                                              "loop.0004.fga", "loop.4a.vf", "notes.txt"}));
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
    touch(dir + "/f.13.exr");  // number 13 once the gap is filled, in another padding
    touch(dir + "/f.0013.exr");
    test::expect_error([&] { io::find_frame_files(dir, "exr"); },
                       {"f.0013.exr", "f.13.exr", "both carry frame number 13"});
    test::expect_error([&] { io::find_frame_files(dir + "/none.%04d.exr", "exr"); }, {"none.%04d.exr", "no file matches"});
    test::expect_error([&] { io::find_frame_files(dir + "/missing.exr", "exr"); }, {"missing.exr", "does not exist"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%4d.exr", "exr"); }, {"f.%4d.exr", "%04d", "%d or %0Nd"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%04d.%04d.exr", "exr"); }, {"more than one", "'%'"});
    test::expect_error([&] { io::find_frame_files("", "exr"); }, {"empty"});
}

TEST(FrameFiles, MalformedPatternsSayWhatIsWrong) {
    const std::string dir = test::scratch_dir("ff_malformed");
    test::expect_error([&] { io::find_frame_files(dir + "/f.##.#.exr", "exr"); }, {"f.##.#.exr", "two runs of '#'"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.##.%d.exr", "exr"); }, {"f.##.%d.exr", "mixes '#' and '%'"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%s.exr", "exr"); }, {"f.%s.exr", "%d or %0Nd"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%0d.exr", "exr"); }, {"f.%0d.exr", "width 1-18"});
    test::expect_error([&] { io::find_frame_files(dir + "/f.%099d.exr", "exr"); }, {"%099d", "width 1-18"});
    test::expect_error([&] { io::find_frame_files(dir + "/d_%02d/f.%04d.exr", "exr"); },
                       {"d_%02d/f.%04d.exr", "not the directory"});
    test::expect_error([&] { io::frame_file_name(dir + "/f.exr", 1); }, {"f.exr", "not a frame pattern"});
    test::expect_error([&] { io::frame_file_name(dir + "/f.%04d.exr", -1); }, {"f.%04d.exr", "-1", "negative"});
}

TEST(FrameFiles, GapNamesEveryFrameMissingAndTheCallersAdvice) {
    const std::string dir = test::scratch_dir("ff_gaps");
    for (int i : {1, 2, 5, 9}) touch(io::frame_file_name(dir + "/v.%d.vf", i));
    io::FrameFileOptions o;
    o.gap_advice = "fill them with --fill-gaps";
    test::expect_error([&] { io::find_frame_files(dir + "/v.%d.vf", "vf", o); },
                       {"frames 3 to 4 are missing", "v.2.vf", "v.5.vf", "5 frames missing in all",
                        "; fill them with --fill-gaps"});
}

TEST(FrameFiles, AllowGapsReturnsTheFilesAndMissingFrameNumbersListsThem) {
    const std::string dir = test::scratch_dir("ff_allow_gaps");
    for (int i : {88, 89, 90, 92, 95}) touch(io::frame_file_name(dir + "/fluid_data_####.vdb", i));
    io::FrameFileOptions o;
    o.allow_gaps = true;
    for (const std::string& input : {dir + "/fluid_data_%04d.vdb", dir}) {
        const auto files = io::find_frame_files(input, ".vdb", o);  // with or without the dot
        ASSERT_EQ(files.size(), 5u) << input;
        EXPECT_EQ(files[3].number, 92);
        EXPECT_EQ(files[3].path, dir + "/fluid_data_0092.vdb");
        EXPECT_EQ(io::missing_frame_numbers(files), (std::vector<long long>{91, 93, 94})) << input;
        test::expect_error([&] { io::find_frame_files(input, "vdb"); }, {"frame 91 is missing", "0090", "0092"});
    }
    EXPECT_TRUE(io::missing_frame_numbers({}).empty());
    EXPECT_TRUE(io::missing_frame_numbers({{"a.1.vf", 1}, {"a.2.vf", 2}}).empty());
    test::expect_error([] { io::missing_frame_numbers({{"a.2.vf", 2}, {"a.1.vf", 1}}); },
                       {"a.2.vf", "a.1.vf", "not in increasing"});
    test::expect_error([] { io::missing_frame_numbers({{"a.1.vf", 1}, {"a.9999999.vf", 9999999}}); },
                       {"a.1.vf", "a.9999999.vf", "not one sequence"});
}

TEST(FrameFiles, DirectoryWithTwoSequencesListsThemAndSuggestsAPattern) {
    const std::string dir = test::scratch_dir("ff_two_sequences");
    for (int i = 1; i <= 3; ++i) touch(io::frame_file_name(dir + "/smoke_%04d.vdb", i));
    touch(dir + "/fire_0001.vdb");
    test::expect_error([&] { io::find_frame_files(dir, "vdb"); },
                       {"more than one sequence", "fire_%04d.vdb (1 file)", "smoke_%04d.vdb (3 files)",
                        "give a pattern such as " + dir + "/smoke_%04d.vdb"});
    // The suggested pattern works, and so does the other one.
    EXPECT_EQ(io::find_frame_files(dir + "/smoke_%04d.vdb", "vdb").size(), 3u);
    EXPECT_EQ(io::find_frame_files(dir + "/fire_%04d.vdb", "vdb").size(), 1u);
    // A file with no number beside a sequence is another sequence too.
    const std::string other = test::scratch_dir("ff_unnumbered");
    touch(other + "/a_7.exr");
    touch(other + "/a_8.exr");
    touch(other + "/preview.EXR");
    test::expect_error([&] { io::find_frame_files(other, "exr"); },
                       {"more than one sequence", "a_%d.exr (2 files)", "preview.EXR (no frame number)"});
    test::expect_error([&] { io::find_frame_files(test::scratch_dir("ff_empty"), "exr"); },
                       {"ff_empty", "holds no .exr files"});
}

TEST(FrameFiles, SingleFileIsItsOwnSequence) {
    const std::string dir = test::scratch_dir("ff_single");
    touch(dir + "/one.exr");
    const auto files = io::find_frame_files(dir + "/one.exr", "exr");
    ASSERT_EQ(files.size(), 1u);
    EXPECT_EQ(files[0].path, dir + "/one.exr");
    EXPECT_EQ(files[0].number, 0);  // no number in the name
    EXPECT_FALSE(io::is_frame_pattern(dir + "/one.exr"));
    EXPECT_TRUE(io::is_frame_pattern("one.##.exr"));
    touch(dir + "/fluid_data_0088.vdb");
    EXPECT_EQ(io::find_frame_files(dir + "/fluid_data_0088.vdb", "vdb").at(0).number, 88);
    // A directory holding one file without a number: that file, frame 0.
    const auto in_dir = io::find_frame_files(dir, "exr");
    ASSERT_EQ(in_dir.size(), 1u);
    EXPECT_EQ(in_dir[0].path, dir + "/one.exr");
    EXPECT_EQ(in_dir[0].number, 0);
}

}  // namespace
}  // namespace loopfield
