#include "multigrid.hpp"

#include <algorithm>

namespace loopfield {
namespace plume {
namespace detail {

namespace {
constexpr int kSmoothingSweeps = 2;   // red-black sweeps before and after each coarse correction
constexpr int kCoarsestSweeps = 16;   // on the coarsest level, each way
constexpr int kMinimumSide = 4;       // stop coarsening before a side would drop below this
}  // namespace

Multigrid::Multigrid(glm::ivec3 cells, const SliceExecutor& exec) : exec_(exec) {
    glm::ivec3 n = cells;
    double scale = 1.0;
    for (;;) {
        const std::size_t count = std::size_t(n.x) * n.y * n.z;
        levels_.push_back({n, scale, std::vector<double>(count), std::vector<double>(count), std::vector<double>(count)});
        const glm::ivec3 next = (n + 1) / 2;
        if (std::min({next.x, next.y, next.z}) < kMinimumSide) break;
        n = next;
        // Sum restriction of 8 children against a stencil at twice the spacing: 8 * (1/4) = 2.
        scale *= 2.0;
    }
}

void Multigrid::smooth(const Level& level, std::vector<double>& x, const std::vector<double>& b, int colour) const {
    const glm::ivec3 n = level.n;
    const double inv_scale = 1.0 / level.scale;
    exec_.for_each(n.z, [&](int k) {
        for (int j = 0; j < n.y; ++j) {
            const std::size_t row = std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * k);
            for (int i = (colour + j + k) & 1; i < n.x; i += 2) {
                const std::size_t c = row + std::size_t(i);
                double diag, off;
                stencil(n, x, i, j, k, c, diag, off);
                x[c] = (b[c] * inv_scale + off) / diag;
            }
        }
    });
}

void Multigrid::residual(const Level& level, const std::vector<double>& x, const std::vector<double>& b,
                         std::vector<double>& r) const {
    const glm::ivec3 n = level.n;
    exec_.for_each(n.z, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const std::size_t c = std::size_t(i + n.x * (j + n.y * k));
                double diag, off;
                stencil(n, x, i, j, k, c, diag, off);
                r[c] = b[c] - level.scale * (diag * x[c] - off);
            }
    });
}

void Multigrid::cycle(std::size_t l, std::vector<double>& x, const std::vector<double>& b) {
    const Level& level = levels_[l];
    std::fill(x.begin(), x.end(), 0.0);
    const bool coarsest = l + 1 == levels_.size();
    const int sweeps = coarsest ? kCoarsestSweeps : kSmoothingSweeps;
    for (int s = 0; s < sweeps; ++s) {
        smooth(level, x, b, 0);
        smooth(level, x, b, 1);
    }
    if (!coarsest) {
        Level& coarse = levels_[l + 1];
        std::vector<double>& r = levels_[l].r;
        residual(level, x, b, r);
        const glm::ivec3 n = level.n, m = coarse.n;
        // Sum restriction: each coarse cell gathers its (up to 8) children, one coarse slice per task.
        exec_.for_each(m.z, [&](int kc) {
            for (int jc = 0; jc < m.y; ++jc)
                for (int ic = 0; ic < m.x; ++ic) {
                    double s = 0.0;
                    for (int k = 2 * kc; k < std::min(2 * kc + 2, n.z); ++k)
                        for (int j = 2 * jc; j < std::min(2 * jc + 2, n.y); ++j)
                            for (int i = 2 * ic; i < std::min(2 * ic + 2, n.x); ++i)
                                s += r[std::size_t(i + n.x * (j + n.y * k))];
                    coarse.b[std::size_t(ic + m.x * (jc + m.y * kc))] = s;
                }
        });
        cycle(l + 1, coarse.x, coarse.b);
        exec_.for_each(n.z, [&](int k) {
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i)
                    x[std::size_t(i + n.x * (j + n.y * k))] += coarse.x[std::size_t(i / 2 + m.x * (j / 2 + m.y * (k / 2)))];
        });
    }
    for (int s = 0; s < sweeps; ++s) {
        smooth(level, x, b, 1);
        smooth(level, x, b, 0);
    }
}

void Multigrid::apply(const std::vector<double>& r, std::vector<double>& z) {
    cycle(0, z, r);
}

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
