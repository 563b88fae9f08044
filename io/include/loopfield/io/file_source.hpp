// loopfield — a frame sequence stored one file per frame, loaded on demand.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "loopfield/grid.hpp"
#include "loopfield/io/frame_files.hpp"

namespace loopfield::io {

/// A FrameSource over numbered files: load(i) reads file i when the bake asks
/// for it, so memory stays bounded by the frames in use, not the sequence.
/// Every loaded frame is checked against the source's grid (a file whose grid
/// differs, or that changed since opening, is an Error naming it) and
/// validated (no NaN or Inf).
class FileFrameSource final : public FrameSource {
public:
    /// Reads one file; sets `grid` to the grid the file holds.
    using Reader = std::function<Frame(const std::string& path, Grid& grid)>;

    /// Throws Error if `files` is empty, the grid is invalid, fps not positive, or reader empty.
    FileFrameSource(std::vector<FrameFile> files, const Grid& grid, double fps, Reader reader);

    const Grid& grid() const override { return grid_; }
    double fps() const override { return fps_; }
    int frame_count() const override { return int(files_.size()); }
    std::shared_ptr<const Frame> load(int index) override;
    const std::vector<FrameFile>& files() const { return files_; }

private:
    std::vector<FrameFile> files_;
    Grid grid_;
    double fps_;
    Reader reader_;
};

/// Loads every frame of a source into memory.
Sequence read_all(FrameSource& source);

/// Unity .vf files (one file, a pattern or a directory; see find_frame_files)
/// as a sequence: .vf carries no placement, so origin and voxel size come
/// from `placement`. The first file gives the grid.
std::unique_ptr<FileFrameSource> open_vf_sequence(const std::string& input, const Grid& placement, double fps);

/// Unreal .fga files as a sequence; the grid comes from the first file's box,
/// which must have cubic voxels.
std::unique_ptr<FileFrameSource> open_fga_sequence(const std::string& input, double fps);

}  // namespace loopfield::io
