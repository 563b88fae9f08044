#include "advect.hpp"

#include <algorithm>

#include <glm/common.hpp>

namespace loopfield {
namespace plume {
namespace detail {

namespace {

// Samples outside the advected region (ghost layers) keep their source values.
void keep_outside_region(const AdvectedSet& set) {
    for (std::size_t f = 0; f < set.src.size(); ++f) {
        const Field3& s = *set.src[f];
        Field3& d = *set.dst[f];
        for (int k = 0; k < s.n.z; ++k)
            for (int j = 0; j < s.n.y; ++j)
                for (int i = 0; i < s.n.x; ++i)
                    if (i >= set.region.x || j >= set.region.y || k >= set.region.z) d(i, j, k) = s(i, j, k);
    }
}

}  // namespace

void Advector::set_velocity(const MacVelocity& velocity, const SliceExecutor& exec) {
    average_to_centres(velocity, centred_, exec);
}

inline glm::vec3 Advector::velocity_at(glm::vec3 p) const {
    // Voxel centres sit at p = index + 1/2; clamp to the outermost centres.
    const glm::vec3 u = glm::clamp(p - 0.5f, glm::vec3(0.0f), glm::vec3(cells_ - 1));
    const int i = std::min(int(u.x), cells_.x - 2), j = std::min(int(u.y), cells_.y - 2),
              k = std::min(int(u.z), cells_.z - 2);
    const glm::vec3 f = u - glm::vec3(i, j, k);
    const std::size_t sy = std::size_t(cells_.x), sz = std::size_t(cells_.x) * cells_.y;
    const glm::vec3* c = centred_.data() + std::size_t(i) + sy * std::size_t(j) + sz * std::size_t(k);
    const glm::vec3 x00 = c[0] + f.x * (c[1] - c[0]), x10 = c[sy] + f.x * (c[sy + 1] - c[sy]);
    const glm::vec3 x01 = c[sz] + f.x * (c[sz + 1] - c[sz]), x11 = c[sy + sz] + f.x * (c[sy + sz + 1] - c[sy + sz]);
    const glm::vec3 y0 = x00 + f.y * (x10 - x00), y1 = x01 + f.y * (x11 - x01);
    return y0 + f.z * (y1 - y0);
}

inline glm::vec3 Advector::trace(glm::vec3 p, float dt_cells) const {
    const glm::vec3 box(cells_);
    const glm::vec3 mid = glm::clamp(p - 0.5f * dt_cells * velocity_at(p), glm::vec3(0.0f), box);
    return glm::clamp(p - dt_cells * velocity_at(mid), glm::vec3(0.0f), box);
}

void Advector::advect(const AdvectedSet& set, float dt_cells, const SliceExecutor& exec) {
    const std::size_t count = set.src.size();
    const bool maccormack = mode_ == Advection::maccormack;
    if (maccormack) {
        hat_.resize(count);
        lo_.resize(count);
        hi_.resize(count);
        for (std::size_t f = 0; f < count; ++f) {
            hat_[f] = *set.src[f];  // keeps samples outside the region (ghosts) for the reverse trace
            if (lo_[f].n != set.src[f]->n) lo_[f] = Field3(set.src[f]->n);
            if (hi_[f].n != set.src[f]->n) hi_[f] = Field3(set.src[f]->n);
        }
    }
    const glm::ivec3 r = set.region;
    // Forward (semi-Lagrangian) step: value at the back-traced departure point.
    exec.for_each(r.z, [&](int k) {
        for (int j = 0; j < r.y; ++j)
            for (int i = 0; i < r.x; ++i) {
                const glm::vec3 p = glm::vec3(i, j, k) + set.offset;
                const glm::vec3 u = trace(p, dt_cells) - set.offset;
                for (std::size_t f = 0; f < count; ++f) {
                    const std::size_t at = set.src[f]->index(i, j, k);
                    if (maccormack)
                        hat_[f].v[at] = set.src[f]->sample(u, lo_[f].v[at], hi_[f].v[at]);
                    else
                        set.dst[f]->v[at] = set.src[f]->sample(u);
                }
            }
    });
    if (!maccormack) {
        keep_outside_region(set);
        return;
    }
    // Reverse step estimates the forward step's error; half of it is added back, then clamped.
    exec.for_each(r.z, [&](int k) {
        for (int j = 0; j < r.y; ++j)
            for (int i = 0; i < r.x; ++i) {
                const glm::vec3 p = glm::vec3(i, j, k) + set.offset;
                const glm::vec3 u = trace(p, -dt_cells) - set.offset;
                for (std::size_t f = 0; f < count; ++f) {
                    const std::size_t at = set.src[f]->index(i, j, k);
                    const float back = hat_[f].sample(u);
                    const float corrected = hat_[f].v[at] + 0.5f * (set.src[f]->v[at] - back);
                    set.dst[f]->v[at] = std::min(std::max(corrected, lo_[f].v[at]), hi_[f].v[at]);
                }
            }
    });
    keep_outside_region(set);
}

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
