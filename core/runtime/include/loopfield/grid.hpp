// loopfield — the voxel grid, frames and sequences (DESIGN.md "Conventions").
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace loopfield {

/// A regular voxel grid. Velocities live at voxel centres; voxel (i, j, k) has
/// its centre at origin + (i + 1/2, j + 1/2, k + 1/2) * voxel_size, and the
/// domain is the box [origin, origin + dims * voxel_size].
struct Grid {
    glm::ivec3 dims{1, 1, 1};
    glm::dvec3 origin{0.0, 0.0, 0.0};
    double voxel_size = 1.0;

    /// Throws Error naming the bad field: a dimension < 1, a voxel size that is
    /// not finite and positive, a non-finite origin, or more voxels than fit.
    void validate() const;

    std::size_t voxel_count() const {
        return std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    }
    /// Linear index, x fastest: x + nx * (y + ny * z).
    std::size_t index(int x, int y, int z) const {
        return std::size_t(x) + std::size_t(dims.x) * (std::size_t(y) + std::size_t(dims.y) * std::size_t(z));
    }
    glm::dvec3 voxel_center(int x, int y, int z) const {
        return origin + (glm::dvec3(x, y, z) + 0.5) * voxel_size;
    }
    /// Continuous index of a world point: u = (p - origin) / h - 1/2, so that
    /// voxel centres sit at integer u.
    glm::dvec3 continuous_index(const glm::dvec3& p) const {
        return (p - origin) / voxel_size - 0.5;
    }
    glm::dvec3 bounds_min() const { return origin; }
    glm::dvec3 bounds_max() const { return origin + glm::dvec3(dims) * voxel_size; }

    bool operator==(const Grid& o) const {
        return dims == o.dims && origin == o.origin && voxel_size == o.voxel_size;
    }
    bool operator!=(const Grid& o) const { return !(*this == o); }
};

/// "64 x 32 x 16 voxels, origin (0, 0, 0), voxel size 0.1" — for messages.
std::string describe(const Grid& grid);

/// One velocity frame: (vx, vy, vz) float32 per voxel, x fastest.
/// glm::vec3 is three packed floats, so data() can be viewed as float[3 * N].
using Frame = std::vector<glm::vec3>;

/// Throws Error if the frame's size does not match the grid, or if any
/// component is NaN or Inf (naming `what`, e.g. "frame 12", and the voxel).
void validate_frame(const Grid& grid, const Frame& frame, const std::string& what);

/// Frames on one grid, with a frame rate.
struct Sequence {
    Grid grid;
    double fps = 24.0;
    std::vector<Frame> frames;

    int frame_count() const { return int(frames.size()); }
    /// Validates the grid, the frame rate, and every frame (sizes, NaN, Inf).
    void validate() const;
};

/// Where the bake reads input frames from. A source may hold every frame in
/// memory or load frames on demand; the bake asks only for the frames that
/// the output frame it is making reads, so memory stays bounded.
class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual const Grid& grid() const = 0;
    virtual double fps() const = 0;
    virtual int frame_count() const = 0;
    /// Frame `index` in [0, frame_count()). Must be safe to call from one
    /// thread at a time; the returned frame stays valid while it is held.
    virtual std::shared_ptr<const Frame> load(int index) = 0;
};

/// A FrameSource over a Sequence in memory: viewed (the sequence must outlive the
/// source) or owned (moved in; frames handed out keep it alive). No frame is copied.
class SequenceSource final : public FrameSource {
public:
    explicit SequenceSource(const Sequence& sequence);
    explicit SequenceSource(Sequence&& sequence);
    const Grid& grid() const override { return sequence_->grid; }
    double fps() const override { return sequence_->fps; }
    int frame_count() const override { return sequence_->frame_count(); }
    std::shared_ptr<const Frame> load(int index) override;

private:
    std::shared_ptr<const Sequence> sequence_;
};

/// Frames [first, first + count) of another source, viewed: frame i is the source's frame
/// first + i. The source must outlive the range.
class FrameRange final : public FrameSource {
public:
    /// Throws Error unless count >= 1 and the range lies inside the source.
    FrameRange(FrameSource& source, int first, int count);
    const Grid& grid() const override { return source_->grid(); }
    double fps() const override { return source_->fps(); }
    int frame_count() const override { return count_; }
    std::shared_ptr<const Frame> load(int index) override;

private:
    FrameSource* source_;
    int first_, count_;
};

}  // namespace loopfield
