// loopfield — NumPy .npy frames: float32, C order, shape (frames, nz, ny, nx, 3).
//
// A small, strict reader and writer of NPY format versions 1.0-3.0. Anything
// else — another dtype, big-endian, Fortran order, another rank — is refused
// with a message naming the file and what was found.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "loopfield/grid.hpp"

namespace loopfield::io {

/// Reads frames from `path`. The file carries no grid placement, so origin and
/// voxel size come from `placement` (its dims are replaced by the file's); the
/// frame rate is `fps` (finite, > 0). Every frame is validated (no NaN or Inf);
/// every error, the placement's included, names the file.
Sequence read_npy(const std::string& path, const Grid& placement = {}, double fps = 24.0);

/// The same file read frame by frame, when the bake asks (one positioned read per frame, nothing
/// mapped), so memory is the frames in use, not the file. The header is checked at once; each
/// frame is validated when it is read. One thread at a time, as FrameSource says.
class NpyFrameSource final : public FrameSource {
public:
    NpyFrameSource(const std::string& path, const Grid& placement = {}, double fps = 24.0);
    ~NpyFrameSource() override;
    NpyFrameSource(const NpyFrameSource&) = delete;
    NpyFrameSource& operator=(const NpyFrameSource&) = delete;

    const Grid& grid() const override;
    double fps() const override;
    int frame_count() const override;
    std::shared_ptr<const Frame> load(int index) override;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Writes the sequence's frames as (frames, nz, ny, nx, 3) float32; written to
/// a temporary file beside `path` and renamed, so no half file is ever left.
void write_npy(const std::string& path, const Sequence& sequence);

/// Calls `produce` with a function that writes one frame; `produce` calls it once per frame, in
/// order, `frame_count` times.
using FrameProducer = std::function<void(const std::function<void(const Frame& frame)>& add)>;
/// The same file, written as its frames are made (memory: one frame): the bake's output straight
/// to disk. A wrong number of frames, a frame off the grid, or an exception from `produce` leaves
/// no file (and `path` as it was), and throws Error naming the file.
void write_npy_frames(const std::string& path, const Grid& grid, int frame_count, const FrameProducer& produce);

}  // namespace loopfield::io
