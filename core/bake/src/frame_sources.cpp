#include "loopfield/frame_sources.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "loopfield/error.hpp"

namespace loopfield {

void validate_grid_and_fps(const Grid& grid, double fps) {
    grid.validate();
    if (!std::isfinite(fps) || fps <= 0) throw Error("fps: " + std::to_string(fps) + " is not a finite positive frame rate");
}

void check_frame_index(const FrameSource& source, int index) {
    if (index < 0 || index >= source.frame_count())
        throw Error("frame " + std::to_string(index) + " is outside [0, " + std::to_string(source.frame_count()) + ")");
}

std::vector<std::shared_ptr<const Frame>> load_frames(FrameSource& source, int first, int count) {
    if (count < 0) count = source.frame_count() - first;
    if (first < 0 || count < 0 || first + count > source.frame_count())
        throw Error("frames [" + std::to_string(first) + ", " + std::to_string(first + count) + ") are outside the " +
                    std::to_string(source.frame_count()) + " frames");
    std::vector<std::shared_ptr<const Frame>> frames;
    frames.reserve(std::size_t(count));
    for (int i = first; i < first + count; ++i) {
        frames.push_back(source.load(i));
        validate_frame(source.grid(), *frames.back(), "frame " + std::to_string(i));
    }
    return frames;
}

BorrowedSource::BorrowedSource(const Grid& grid, double fps, const float* data, std::size_t float_count,
                               int frame_count)
    : grid_(grid), fps_(fps), data_(data), frame_count_(frame_count) {
    validate_grid_and_fps(grid, fps);
    if (frame_count < 1) throw Error("frame_count: " + std::to_string(frame_count) + ", must be at least 1");
    if (!data) throw Error("frame data: null pointer");
    const std::size_t per_frame = 3 * grid.voxel_count();  // fits: Grid::validate bounds the bytes of a frame
    const std::string given = "float_count is " + std::to_string(float_count) + ", " + std::to_string(frame_count) +
                              " frames of " + describe(grid) + " need ";
    if (per_frame > std::numeric_limits<std::size_t>::max() / std::size_t(frame_count))
        throw BufferTooSmall(given + "more than " + std::to_string(std::numeric_limits<std::size_t>::max()));
    const std::size_t needed = std::size_t(frame_count) * per_frame;
    if (float_count < needed) throw BufferTooSmall(given + std::to_string(needed));
}

std::shared_ptr<const Frame> BorrowedSource::load(int index) {
    check_frame_index(*this, index);
    const std::size_t voxels = grid_.voxel_count();
    auto frame = std::make_shared<Frame>(voxels);
    std::memcpy(frame->data(), data_ + std::size_t(index) * 3 * voxels, voxels * sizeof(glm::vec3));
    return frame;
}

CallbackSource::CallbackSource(const Grid& grid, double fps, int frame_count, Loader load)
    : grid_(grid), fps_(fps), frame_count_(frame_count), load_(std::move(load)) {
    validate_grid_and_fps(grid, fps);
    if (frame_count < 1) throw Error("frame_count: " + std::to_string(frame_count) + ", must be at least 1");
    if (!load_) throw Error("frame loader: none given");
}

std::shared_ptr<const Frame> CallbackSource::load(int index) {
    check_frame_index(*this, index);
    auto frame = std::make_shared<Frame>(grid_.voxel_count());
    load_(index, *frame);
    return frame;
}

}  // namespace loopfield
