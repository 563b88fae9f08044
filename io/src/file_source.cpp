#include "loopfield/io/file_source.hpp"

#include <cmath>

#include "loopfield/error.hpp"
#include "loopfield/io/engine_formats.hpp"

namespace loopfield::io {

FileFrameSource::FileFrameSource(std::vector<FrameFile> files, const Grid& grid, double fps, Reader reader)
    : files_(std::move(files)), grid_(grid), fps_(fps), reader_(std::move(reader)) {
    if (files_.empty()) throw Error("frame files: the sequence holds no files");
    grid_.validate();
    if (!(std::isfinite(fps_) && fps_ > 0)) throw Error(files_.front().path + ": frame rate " + std::to_string(fps_) + " is not positive");
    if (!reader_) throw Error(files_.front().path + ": no reader for the frame files");
}

std::shared_ptr<const Frame> FileFrameSource::load(int index) {
    if (index < 0 || index >= frame_count())
        throw Error("frame files: frame " + std::to_string(index) + " is outside [0, " + std::to_string(frame_count()) + ")");
    const std::string& path = files_[std::size_t(index)].path;
    Grid grid;
    auto frame = std::make_shared<Frame>(reader_(path, grid));
    if (grid != grid_)
        throw Error(path + ": grid " + describe(grid) + " differs from " + describe(grid_) + " of " + files_.front().path);
    validate_frame(grid_, *frame, path);
    return frame;
}

Sequence read_all(FrameSource& source) {
    Sequence seq;
    seq.grid = source.grid();
    seq.fps = source.fps();
    seq.frames.reserve(std::size_t(source.frame_count()));
    for (int i = 0; i < source.frame_count(); ++i) seq.frames.push_back(*source.load(i));
    return seq;
}

std::unique_ptr<FileFrameSource> open_vf_sequence(const std::string& input, const Grid& placement, double fps) {
    auto read = [placement](const std::string& path, Grid& grid) {
        BoxFrame f = read_vf(path);
        grid = placement;
        grid.dims = f.dims;
        return std::move(f.frame);
    };
    std::vector<FrameFile> files = find_frame_files(input, "vf");
    Grid grid;
    read(files.front().path, grid);
    return std::make_unique<FileFrameSource>(std::move(files), grid, fps, read);
}

std::unique_ptr<FileFrameSource> open_fga_sequence(const std::string& input, double fps) {
    auto read = [](const std::string& path, Grid& grid) {
        BoxFrame f = read_fga(path);
        grid = cubic_grid(f, path);
        return std::move(f.frame);
    };
    std::vector<FrameFile> files = find_frame_files(input, "fga");
    Grid grid;
    read(files.front().path, grid);
    return std::make_unique<FileFrameSource>(std::move(files), grid, fps, read);
}

}  // namespace loopfield::io
