// loopfield — the user's flow line and the cube blocks placed along it (DESIGN.md steps 2-3).
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield {

/// A polyline through the centre of the flow, in world coordinates.
struct FlowLine {
    std::vector<glm::dvec3> points;

    /// At least 2 points, all finite, and a total length > 0; throws Error otherwise.
    void validate() const;
    double length() const;
};

/// n points at equal arc length along the line, both ends included; n = 1 gives
/// the point halfway along. Throws Error for n < 1 or an invalid line.
std::vector<glm::dvec3> points_along(const FlowLine& line, int n);
/// The points at `fractions` of the line's arc length (ascending, in [0, 1]); throws Error
/// naming the first that is not.
std::vector<glm::dvec3> points_at(const FlowLine& line, const std::vector<double>& fractions);

/// A cube block of side b voxels around a point of the flow line, clipped to the
/// grid. Voxels [begin, end) on each axis; a block wholly outside the grid is empty
/// but keeps its index, so the schedule's phases do not shift.
struct Block {
    glm::dvec3 center;          // the flow-line point, world coordinates
    glm::ivec3 begin{0, 0, 0};  // first voxel, inclusive
    glm::ivec3 end{0, 0, 0};    // last voxel + 1, exclusive

    bool empty() const { return !(begin.x < end.x && begin.y < end.y && begin.z < end.z); }
    std::size_t voxel_count() const {
        return empty() ? 0 : std::size_t(end.x - begin.x) * std::size_t(end.y - begin.y) * std::size_t(end.z - begin.z);
    }
    bool contains(int x, int y, int z) const {
        return x >= begin.x && x < end.x && y >= begin.y && y < end.y && z >= begin.z && z < end.z;
    }
};

/// Places `count` blocks of side `block_size` voxels at the points_along() the line, or at
/// `positions` (fractions of its arc length, see points_at()) when given.
/// On each axis the first voxel is floor(u(c) - (b - 1)/2 + 1/2), u the continuous
/// index of the centre c, and the block is b voxels long before clipping.
/// Throws Error for count < 1, block_size < 1, an invalid line, or when every
/// block falls outside the grid.
std::vector<Block> place_blocks(const Grid& grid, const FlowLine& line, int count, int block_size,
                                const std::vector<double>& positions = {});

}  // namespace loopfield
