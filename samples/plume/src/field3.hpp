// A dense float grid with clamped trilinear sampling, and the staggered (MAC) velocity made of three.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "parallel.hpp"

namespace loopfield {
namespace plume {
namespace detail {

struct Field3 {
    glm::ivec3 n{0, 0, 0};
    std::vector<float> v;

    Field3() = default;
    explicit Field3(glm::ivec3 dims, float value = 0.0f)
        : n(dims), v(std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z), value) {}

    std::size_t index(int i, int j, int k) const {
        return std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k));
    }
    float& operator()(int i, int j, int k) { return v[index(i, j, k)]; }
    float operator()(int i, int j, int k) const { return v[index(i, j, k)]; }

    /// Trilinear value at continuous index u (sample (i, j, k) sits at u = (i, j, k)), clamped to the
    /// grid, so outside it the border value continues. Needs at least 2 samples per axis.
    float sample(glm::vec3 u) const {
        int i, j, k;
        float fx, fy, fz;
        cell(u.x, n.x, i, fx);
        cell(u.y, n.y, j, fy);
        cell(u.z, n.z, k, fz);
        const std::size_t sy = std::size_t(n.x), sz = std::size_t(n.x) * std::size_t(n.y);
        const float* p = v.data() + index(i, j, k);
        const float x00 = p[0] + fx * (p[1] - p[0]), x10 = p[sy] + fx * (p[sy + 1] - p[sy]);
        const float x01 = p[sz] + fx * (p[sz + 1] - p[sz]), x11 = p[sy + sz] + fx * (p[sy + sz + 1] - p[sy + sz]);
        const float y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
        return y0 + fz * (y1 - y0);
    }
    /// As sample(), also returning the smallest and largest of the 8 samples used (MacCormack's clamp).
    float sample(glm::vec3 u, float& lo, float& hi) const {
        int i, j, k;
        float fx, fy, fz;
        cell(u.x, n.x, i, fx);
        cell(u.y, n.y, j, fy);
        cell(u.z, n.z, k, fz);
        const std::size_t sx = 1, sy = std::size_t(n.x), sz = std::size_t(n.x) * std::size_t(n.y);
        const float* p = v.data() + index(i, j, k);
        const float c000 = p[0], c100 = p[sx], c010 = p[sy], c110 = p[sx + sy];
        const float c001 = p[sz], c101 = p[sx + sz], c011 = p[sy + sz], c111 = p[sx + sy + sz];
        lo = std::min({c000, c100, c010, c110, c001, c101, c011, c111});
        hi = std::max({c000, c100, c010, c110, c001, c101, c011, c111});
        const float x00 = c000 + fx * (c100 - c000), x10 = c010 + fx * (c110 - c010);
        const float x01 = c001 + fx * (c101 - c001), x11 = c011 + fx * (c111 - c011);
        const float y0 = x00 + fy * (x10 - x00), y1 = x01 + fy * (x11 - x01);
        return y0 + fz * (y1 - y0);
    }

private:
    static void cell(float x, int count, int& i, float& f) {
        x = std::min(std::max(x, 0.0f), float(count - 1));
        i = std::min(int(x), count - 2);
        f = x - float(i);
    }
};

/// Velocity on a MAC grid of nx x ny x nz cells: u on x-faces (nx+1, ny, nz), v on y-faces,
/// w on z-faces. Positions are in cell units: cell (i, j, k) spans [i, i+1] x [j, j+1] x [k, k+1].
struct MacVelocity {
    Field3 u, v, w;

    MacVelocity() = default;
    explicit MacVelocity(glm::ivec3 n)
        : u({n.x + 1, n.y, n.z}), v({n.x, n.y + 1, n.z}), w({n.x, n.y, n.z + 1}) {}

    /// Where each component's sample (0, 0, 0) sits, in cell units.
    static glm::vec3 u_offset() { return {0.0f, 0.5f, 0.5f}; }
    static glm::vec3 v_offset() { return {0.5f, 0.0f, 0.5f}; }
    static glm::vec3 w_offset() { return {0.5f, 0.5f, 0.0f}; }

    glm::ivec3 cells() const { return {w.n.x, w.n.y, u.n.z}; }
};

/// Velocity at voxel centres, the average of the two faces on each axis; out is resized to the cell count.
inline void average_to_centres(const MacVelocity& velocity, std::vector<glm::vec3>& out, const SliceExecutor& exec) {
    const glm::ivec3 n = velocity.cells();
    out.resize(std::size_t(n.x) * n.y * n.z);
    exec.for_each(n.z, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i)
                out[std::size_t(i) + std::size_t(n.x) * (j + std::size_t(n.y) * k)] =
                    glm::vec3(0.5f * (velocity.u(i, j, k) + velocity.u(i + 1, j, k)),
                              0.5f * (velocity.v(i, j, k) + velocity.v(i, j + 1, k)),
                              0.5f * (velocity.w(i, j, k) + velocity.w(i, j, k + 1)));
    });
}

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
