#include "loopfield/io/box_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/common.hpp>

#include "loopfield/error.hpp"
#include "io_util.hpp"

namespace loopfield::io {
using detail::dims_text;
namespace {

// Trilinear interpolation at continuous index u, clamped to [0, n - 1] per axis.
glm::vec3 trilinear_at_index(const Grid& grid, const Frame& frame, const glm::dvec3& u) {
    int i0[3], i1[3];
    float w[3];
    for (int a = 0; a < 3; ++a) {
        const int n = grid.dims[a];
        const double c = std::clamp(u[a], 0.0, double(n - 1));
        i0[a] = std::min(int(std::floor(c)), n - 1);
        i1[a] = std::min(i0[a] + 1, n - 1);
        w[a] = float(c - i0[a]);
    }
    auto at = [&](int x, int y, int z) { return frame[grid.index(x, y, z)]; };
    const glm::vec3 z0 = glm::mix(glm::mix(at(i0[0], i0[1], i0[2]), at(i1[0], i0[1], i0[2]), w[0]),
                                  glm::mix(at(i0[0], i1[1], i0[2]), at(i1[0], i1[1], i0[2]), w[0]), w[1]);
    const glm::vec3 z1 = glm::mix(glm::mix(at(i0[0], i0[1], i1[2]), at(i1[0], i0[1], i1[2]), w[0]),
                                  glm::mix(at(i0[0], i1[1], i1[2]), at(i1[0], i1[1], i1[2]), w[0]), w[1]);
    return glm::mix(z0, z1, w[2]);
}

}  // namespace

BoxFrame box_frame(const Grid& grid, Frame frame) {
    grid.validate();
    if (frame.size() != grid.voxel_count())
        throw Error("frame holds " + std::to_string(frame.size()) + " voxels, " + describe(grid) + " has " +
                    std::to_string(grid.voxel_count()));
    return {grid.dims, grid.bounds_min(), grid.bounds_max(), std::move(frame)};
}

Grid cubic_grid(const BoxFrame& box, const std::string& what) {
    const glm::dvec3 edge = (box.bounds_max - box.bounds_min) / glm::dvec3(box.dims);
    const double h = edge.x;
    for (int a = 1; a < 3; ++a)
        if (!(std::fabs(edge[a] - h) <= 1e-5 * std::fabs(h))) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          ": voxels are not cubes (edges %g, %g, %g); loopfield grids need cubic voxels", edge.x,
                          edge.y, edge.z);
            throw Error(what + buf);
        }
    Grid grid;
    grid.dims = box.dims;
    grid.origin = box.bounds_min;
    grid.voxel_size = h;
    try {
        grid.validate();
    } catch (const Error& e) {
        throw Error(what + ": " + e.what());
    }
    return grid;
}

glm::vec3 sample_trilinear(const Grid& grid, const Frame& frame, const glm::dvec3& p) {
    return trilinear_at_index(grid, frame, grid.continuous_index(p));
}

BoxFrame resample_trilinear(const Grid& grid, const Frame& frame, const glm::ivec3& dims) {
    grid.validate();
    if (dims.x < 1 || dims.y < 1 || dims.z < 1) throw Error("resample size " + dims_text(dims) + " has an axis below 1");
    if (frame.size() != grid.voxel_count())
        throw Error("resample: frame holds " + std::to_string(frame.size()) + " voxels, " + describe(grid) + " has " +
                    std::to_string(grid.voxel_count()));
    BoxFrame out{dims, grid.bounds_min(), grid.bounds_max(), {}};
    out.frame.resize(std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z));
    // New voxel centre i sits at source continuous index (i + 1/2) * n_src / n_dst - 1/2 on each axis.
    const glm::dvec3 scale = glm::dvec3(grid.dims) / glm::dvec3(dims);
    std::size_t o = 0;
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                out.frame[o++] = trilinear_at_index(grid, frame, (glm::dvec3(i, j, k) + 0.5) * scale - 0.5);
    return out;
}

}  // namespace loopfield::io
