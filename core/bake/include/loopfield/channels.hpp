// loopfield — scalar channels (density, temperature, flame) looped through the velocity's own
// per-voxel schedule, so that smoke and fire rendered from the loop move with the loop's flow.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "loopfield/bake.hpp"
#include "loopfield/grid.hpp"

namespace loopfield {

/// One scalar frame: a float per voxel, x fastest, on the velocity's grid.
using ScalarFrame = std::vector<float>;

/// Throws Error if the frame's size does not match the grid, or if a value is NaN or Inf
/// (naming `what`, e.g. "density frame 12", and the voxel).
void validate_scalar_frame(const Grid& grid, const ScalarFrame& frame, const std::string& what);

/// Where the bake reads a scalar channel's frames from, frame for frame with the velocity's
/// FrameSource (same grid, same frame numbers). One thread at a time, as FrameSource.
class ScalarSource {
public:
    virtual ~ScalarSource() = default;
    /// The channel's name as files carry it ("density", "flame", "temperature").
    virtual const std::string& name() const = 0;
    virtual const Grid& grid() const = 0;
    virtual int frame_count() const = 0;
    virtual std::shared_ptr<const ScalarFrame> load(int index) = 0;
};

/// A ScalarSource over frames in memory (moved in; no frame is copied when loaded).
class ScalarFramesSource final : public ScalarSource {
public:
    /// Throws Error naming the channel if the grid is invalid or there are no frames.
    ScalarFramesSource(std::string name, const Grid& grid, std::vector<ScalarFrame> frames);
    const std::string& name() const override { return name_; }
    const Grid& grid() const override { return grid_; }
    int frame_count() const override { return int(frames_->size()); }
    std::shared_ptr<const ScalarFrame> load(int index) override;

private:
    std::string name_;
    Grid grid_;
    std::shared_ptr<const std::vector<ScalarFrame>> frames_;
};

/// Receives output frame t: the velocity and each scalar channel's frame, in the order the
/// channels were given. Valid only during the call.
using ChannelSink = std::function<void(int t, const Frame& velocity, const std::vector<const ScalarFrame*>& scalars)>;

/// bake(), with each scalar channel made by the same recipes as the velocity, voxel by voxel:
/// the same input frames, weights and variance keeping. A scalar voxel whose input values are
/// all non-negative stays non-negative (keeping the variance could take a faint voxel below 0).
/// The projection, if asked for, applies to the velocity only. Throws Error naming the channel
/// if its grid differs from the velocity's or it has fewer frames than the plan needs, and names
/// the frame and voxel of a NaN or Inf.
void bake(FrameSource& velocity, const std::vector<ScalarSource*>& scalars, const BakePlan& plan,
          const ChannelSink& sink, const BakeControl& control = {});

}  // namespace loopfield
