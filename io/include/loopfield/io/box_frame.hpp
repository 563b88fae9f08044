// loopfield — a frame on an axis-aligned box, and trilinear resampling.
#pragma once

#include <string>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield::io {

/// A frame on a box: dims voxels spanning [bounds_min, bounds_max]. Unlike
/// Grid the voxels need not be cubes (.fga files and resampled fields).
struct BoxFrame {
    glm::ivec3 dims{1, 1, 1};
    glm::dvec3 bounds_min{0.0};
    glm::dvec3 bounds_max{1.0};
    Frame frame;
};

/// The BoxFrame covering a grid's domain.
BoxFrame box_frame(const Grid& grid, Frame frame);

/// The Grid of a box with cubic voxels; throws Error naming `what` if the
/// voxel edge differs between axes by more than one part in 10^5.
Grid cubic_grid(const BoxFrame& box, const std::string& what);

/// Resamples a frame to `dims` voxels spanning the same domain box: each new
/// voxel centre is sampled trilinearly (clamped to the border voxels).
/// Throws Error if dims are not positive or the frame does not match the grid.
BoxFrame resample_trilinear(const Grid& grid, const Frame& frame, const glm::ivec3& dims);

/// Trilinear sample of a dense frame at world point p (DESIGN.md "Sampling"),
/// clamped to the border voxels outside the voxel-centre box. The frame must
/// match the grid (not checked here: this is the inner loop of resampling).
glm::vec3 sample_trilinear(const Grid& grid, const Frame& frame, const glm::dvec3& p);

}  // namespace loopfield::io
