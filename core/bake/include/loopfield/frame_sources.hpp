// loopfield — FrameSources for front ends (the C ABI, Python): frames in memory the library does
// not own, and frames a callback produces.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/grid.hpp"

namespace loopfield {

/// Throws Error naming the problem: an invalid grid, or an fps that is not finite and > 0.
void validate_grid_and_fps(const Grid& grid, double fps);

/// `frame_count` contiguous frames of 3 * voxels floats at `data`, read in place: the
/// caller keeps them alive and unchanged. Each load copies one frame.
class BorrowedSource final : public FrameSource {
public:
    /// Throws Error if the grid or fps is invalid, frame_count < 1 or data is null, and
    /// BufferTooSmall if `float_count` is less than frame_count * 3 * voxels (naming both
    /// numbers; a product past SIZE_MAX fits no buffer).
    BorrowedSource(const Grid& grid, double fps, const float* data, std::size_t float_count, int frame_count);
    const Grid& grid() const override { return grid_; }
    double fps() const override { return fps_; }
    int frame_count() const override { return frame_count_; }
    std::shared_ptr<const Frame> load(int index) override;

private:
    Grid grid_;
    double fps_;
    const float* data_;
    int frame_count_;
};

/// Frames produced on demand by `load(index, out)` into a frame of the grid's size.
class CallbackSource final : public FrameSource {
public:
    using Loader = std::function<void(int index, Frame& out)>;
    CallbackSource(const Grid& grid, double fps, int frame_count, Loader load);
    const Grid& grid() const override { return grid_; }
    double fps() const override { return fps_; }
    int frame_count() const override { return frame_count_; }
    std::shared_ptr<const Frame> load(int index) override;

private:
    Grid grid_;
    double fps_;
    int frame_count_;
    Loader load_;
};

/// Throws Error unless index is in [0, source.frame_count()).
void check_frame_index(const FrameSource& source, int index);

/// Frames [first, first + count) of a source, loaded (count < 0: all from first).
std::vector<std::shared_ptr<const Frame>> load_frames(FrameSource& source, int first = 0, int count = -1);

}  // namespace loopfield
