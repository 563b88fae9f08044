// The one input layer: formats by extension, by directory contents and by name, and added formats.
#include <filesystem>
#include <cmath>
#include <fstream>
#include <functional>

#include "loopfield/io/input.hpp"
#include "loopfield/io/npy.hpp"
#include "../test_util.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

Sequence small_sequence() {
    Sequence s;
    s.grid.dims = {2, 3, 4};
    s.fps = 12.0;
    for (int f = 0; f < 3; ++f) s.frames.push_back(Frame(s.grid.voxel_count(), glm::vec3(float(f), 0, 1)));
    return s;
}

}  // namespace

TEST(Input, FormatFromTheExtensionTheDirectoryOrTheOption) {
    const std::string dir = test::scratch_dir("input_formats");
    io::InputOptions o;
    EXPECT_EQ(io::input_format(dir + "/a.NPY", o), "npy");
    EXPECT_EQ(io::input_format(dir + "/frame.%04d.exr", o), "exr");
    std::ofstream(dir + "/f0001.vf").put('x');
    std::ofstream(dir + "/f0002.vf").put('x');
    std::ofstream(dir + "/notes.npy").put('x');  // a whole sequence, not a frame of this one
    EXPECT_EQ(io::input_format(dir, o), "vf");
    std::ofstream(dir + "/f0003.fga").put('x');
    EXPECT_ERROR_WITH(io::input_format(dir, o), "directory holds several kinds of frame files");
    o.format = "FGA";
    EXPECT_EQ(io::input_format(dir, o), "fga");
    EXPECT_ERROR_WITH(io::open_input(dir + "/a.xyz", {}), "a.xyz: unknown input format 'xyz' (supported: npy, exr, vf, fga");
}

TEST(Input, NpyReadsWithThePlacementAndRate) {
    const std::string path = test::scratch_dir("input_npy") + "/in.npy";
    io::write_npy(path, small_sequence());
    io::InputOptions o;
    o.placement.voxel_size = 0.25;
    o.placement.origin = {1, 2, 3};
    o.fps = 30.0;
    io::OpenedInput in = io::open_input(path, o);
    EXPECT_EQ(in.source->frame_count(), 3);
    EXPECT_EQ(in.source->grid().dims, glm::ivec3(2, 3, 4));
    EXPECT_EQ(in.source->grid().voxel_size, 0.25);
    EXPECT_EQ(in.source->grid().origin, glm::dvec3(1, 2, 3));
    EXPECT_EQ(in.source->fps(), 30.0);
    EXPECT_EQ((*in.source->load(2))[5], glm::vec3(2, 0, 1));
    const Sequence whole = io::load_input(path, o);
    EXPECT_EQ(whole.frames, small_sequence().frames);
}

TEST(Input, AnApplicationAddsItsOwnFormat) {
    io::add_input_format("Const", [](const std::string&, const io::InputOptions& o) {
        Sequence s = small_sequence();
        s.fps = o.fps;
        return io::OpenedInput{std::make_unique<SequenceSource>(std::move(s)), "made, not read"};
    });
    const std::vector<std::string> formats = io::input_formats();
    EXPECT_EQ(formats.back(), "const");
    std::string report;
    const Sequence s = io::load_input("anything.const", {}, &report);
    EXPECT_EQ(s.frame_count(), 3);
    EXPECT_EQ(s.fps, 24.0);
    EXPECT_EQ(report, "made, not read");
    EXPECT_ERROR_WITH(io::add_input_format("", nullptr), "a format needs a name and an opener");
}

TEST(Input, NpyFramesAreReadWhenAskedAndCheckedThen) {
    const std::string path = test::scratch_dir("input_npy_lazy") + "/in.npy";
    Sequence s = small_sequence();
    s.frames[1][4].y = std::nanf("");
    io::write_npy(path, s);
    io::NpyFrameSource source(path);
    EXPECT_EQ(source.frame_count(), 3);  // the header only, at open
    EXPECT_EQ((*source.load(2))[0], glm::vec3(2, 0, 1));
    EXPECT_ERROR_WITH(source.load(1), "in.npy: frame 1");
    EXPECT_ERROR_WITH(source.load(3), "frame 3 asked for, the file has 3");
}

TEST(Input, NpyWrittenFrameByFrameOrNotAtAll) {
    const std::string path = test::scratch_dir("input_npy_stream") + "/out.npy";
    const Sequence s = small_sequence();
    io::write_npy_frames(path, s.grid, 3, [&](const std::function<void(const Frame&)>& add) {
        for (const Frame& f : s.frames) add(f);
    });
    EXPECT_EQ(io::read_npy(path).frames, s.frames);
    // Too few frames, too many, or a failure mid-way: the earlier file stays, no temporary is left.
    EXPECT_ERROR_WITH(io::write_npy_frames(path, s.grid, 4,
                                           [&](const std::function<void(const Frame&)>& add) { add(s.frames[0]); }),
                      "1 frames written, its header states 4");
    EXPECT_ERROR_WITH(io::write_npy_frames(path, s.grid, 1,
                                           [&](const std::function<void(const Frame&)>& add) {
                                               add(s.frames[0]);
                                               add(s.frames[1]);
                                           }),
                      "more than the 1 frames its header states");
    EXPECT_ERROR_WITH(io::write_npy_frames(path, s.grid, 3,
                                           [&](const std::function<void(const Frame&)>& add) {
                                               add(s.frames[0]);
                                               throw Error("bake cancelled");
                                           }),
                      "bake cancelled");
    EXPECT_EQ(io::read_npy(path).frames, s.frames);
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
        (void)entry;
        ++files;
    }
    EXPECT_EQ(files, 1);
}
