#include <algorithm>

#include "poisson.hpp"

namespace loopfield::detail {

namespace {
constexpr int kSmoothingSweeps = 2;  // red-black sweeps before and after each coarse correction
constexpr int kCoarsestSweeps = 16;  // on the coarsest level, each way
constexpr int kMinimumSide = 4;      // stop coarsening before a side would drop below this
}  // namespace

Multigrid::Multigrid(glm::ivec3 cells, const OpenFaces& open, SliceExecutor& exec) : open_(open), exec_(exec) {
    glm::ivec3 n = cells;
    double scale = 1.0;
    for (;;) {
        const std::size_t count = std::size_t(n.x) * std::size_t(n.y) * std::size_t(n.z);
        levels_.push_back({n, count, scale, std::vector<double>(count), std::vector<double>(count),
                           std::vector<double>(count)});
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
    exec_.for_each(n.z, level.count, [&](int k) {
        for (int j = 0; j < n.y; ++j) {
            const std::size_t row = std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k));
            for (int i = (colour + j + k) & 1; i < n.x; i += 2) {
                const std::size_t c = row + std::size_t(i);
                double diag, off;
                stencil(n, open_, x, i, j, k, c, diag, off);
                x[c] = (b[c] * inv_scale + off) / diag;
            }
        }
    });
}

void Multigrid::residual(const Level& level, const std::vector<double>& x, const std::vector<double>& b,
                         std::vector<double>& r) const {
    const glm::ivec3 n = level.n;
    exec_.for_each(n.z, level.count, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const std::size_t c = std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k));
                double diag, off;
                stencil(n, open_, x, i, j, k, c, diag, off);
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
        exec_.for_each(m.z, level.count, [&](int kc) {
            for (int jc = 0; jc < m.y; ++jc)
                for (int ic = 0; ic < m.x; ++ic) {
                    double s = 0.0;
                    for (int k = 2 * kc; k < std::min(2 * kc + 2, n.z); ++k)
                        for (int j = 2 * jc; j < std::min(2 * jc + 2, n.y); ++j)
                            for (int i = 2 * ic; i < std::min(2 * ic + 2, n.x); ++i)
                                s += r[std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k))];
                    coarse.b[std::size_t(ic) + std::size_t(m.x) * (std::size_t(jc) + std::size_t(m.y) * std::size_t(kc))] = s;
                }
        });
        cycle(l + 1, coarse.x, coarse.b);
        // Constant prolongation: each fine cell adds its parent's correction.
        exec_.for_each(n.z, level.count, [&](int k) {
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i)
                    x[std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k))] +=
                        coarse.x[std::size_t(i / 2) + std::size_t(m.x) * (std::size_t(j / 2) + std::size_t(m.y) * std::size_t(k / 2))];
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

}  // namespace loopfield::detail
