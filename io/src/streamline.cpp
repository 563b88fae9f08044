#include "loopfield/io/streamline.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"

namespace loopfield::io {
namespace {

bool inside(const Grid& g, const glm::dvec3& p) {
    const glm::dvec3 lo = g.bounds_min(), hi = g.bounds_max();
    return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
}

// Points downstream (sign +1) or upstream (-1) of the seed, seed excluded.
std::vector<glm::dvec3> trace_one_way(const std::function<glm::dvec3(const glm::dvec3&)>& velocity, glm::dvec3 p,
                                      const Grid& grid, double step, int max_steps, double min_speed, double sign) {
    // Unit direction, or zero where the flow stops (ends the line).
    auto direction = [&](const glm::dvec3& x, bool& stalled) {
        const glm::dvec3 v = velocity(x) * sign;
        const double s = glm::length(v);
        if (!(s > min_speed) || !std::isfinite(s)) {
            stalled = true;
            return glm::dvec3(0.0);
        }
        return v / s;
    };
    std::vector<glm::dvec3> out;
    for (int i = 0; i < max_steps; ++i) {
        bool stalled = false;
        const glm::dvec3 k1 = direction(p, stalled);
        const glm::dvec3 k2 = direction(p + 0.5 * step * k1, stalled);
        const glm::dvec3 k3 = direction(p + 0.5 * step * k2, stalled);
        const glm::dvec3 k4 = direction(p + step * k3, stalled);
        if (stalled) break;
        const glm::dvec3 next = p + step / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if (!inside(grid, next)) break;
        out.push_back(next);
        p = next;
    }
    return out;
}

}  // namespace

std::vector<glm::dvec3> trace_streamline(const std::function<glm::dvec3(const glm::dvec3&)>& velocity,
                                         const glm::dvec3& seed, const Grid& grid, const StreamlineOptions& options) {
    grid.validate();
    if (!velocity) throw Error("trace_streamline: no velocity function");
    if (!inside(grid, seed)) throw Error("trace_streamline: seed lies outside the domain " + describe(grid));
    if (!(options.step_voxels > 0) || !std::isfinite(options.step_voxels))
        throw Error("trace_streamline: step " + std::to_string(options.step_voxels) + " voxels is not positive");
    if (options.max_steps < 1) throw Error("trace_streamline: max_steps " + std::to_string(options.max_steps) + " < 1");
    const double step = options.step_voxels * grid.voxel_size;
    const double min_speed = 1e-9 * glm::length(velocity(seed));
    std::vector<glm::dvec3> line;
    if (options.backward) {
        line = trace_one_way(velocity, seed, grid, step, options.max_steps, min_speed, -1.0);
        std::reverse(line.begin(), line.end());
    }
    line.push_back(seed);
    const std::vector<glm::dvec3> down = trace_one_way(velocity, seed, grid, step, options.max_steps, min_speed, 1.0);
    line.insert(line.end(), down.begin(), down.end());
    return line;
}

}  // namespace loopfield::io
