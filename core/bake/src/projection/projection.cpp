#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "loopfield/error.hpp"
#include "loopfield/projection.hpp"
#include "poisson.hpp"

namespace loopfield {

namespace {

void check_options(const ProjectionOptions& o) {
    if (!(std::isfinite(o.tolerance) && o.tolerance > 0.0 && o.tolerance < 1.0)) {
        std::ostringstream s;
        s << "projection: tolerance is " << o.tolerance << ", must be finite and in (0, 1)";
        throw Error(s.str());
    }
    if (o.max_iterations < 1)
        throw Error("projection: max_iterations is " + std::to_string(o.max_iterations) + ", must be at least 1");
    if (o.threads < 0) throw Error("projection: thread count is " + std::to_string(o.threads) + ", must be >= 0");
}

/// The velocity on a MAC grid of n cells, in double so that the corrected faces' divergence is the
/// solve's residual and not float rounding: u on x-faces (nx + 1, ny, nz), v on y-faces, w on z-faces.
struct Faces {
    glm::ivec3 n;
    std::vector<double> u, v, w;

    explicit Faces(glm::ivec3 cells)
        : n(cells),
          u(std::size_t(n.x + 1) * std::size_t(n.y) * std::size_t(n.z)),
          v(std::size_t(n.x) * std::size_t(n.y + 1) * std::size_t(n.z)),
          w(std::size_t(n.x) * std::size_t(n.y) * std::size_t(n.z + 1)) {}

    std::size_t iu(int i, int j, int k) const {
        return std::size_t(i) + std::size_t(n.x + 1) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k));
    }
    std::size_t iv(int i, int j, int k) const {
        return std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y + 1) * std::size_t(k));
    }
    std::size_t iw(int i, int j, int k) const {
        return std::size_t(i) + std::size_t(n.x) * (std::size_t(j) + std::size_t(n.y) * std::size_t(k));
    }
    /// Net outflow of cell (i, j, k), in velocity units (the divergence times h).
    double outflow(int i, int j, int k) const {
        return u[iu(i + 1, j, k)] - u[iu(i, j, k)] + v[iv(i, j + 1, k)] - v[iv(i, j, k)] + w[iw(i, j, k + 1)] -
               w[iw(i, j, k)];
    }
};

/// The normal velocity of the face between cells lo and lo + 1 of a row of n, whose values are a and
/// b (lo = -1 or lo + 1 = n: a boundary face, with only the border cell's value meaningful): their
/// mean inside, the border cell's value on an open face, 0 on a wall.
double face_value(int lo, int n, float a, float b, bool open_lo, bool open_hi) {
    if (lo < 0) return open_lo ? double(b) : 0.0;
    if (lo + 1 >= n) return open_hi ? double(a) : 0.0;
    return 0.5 * (double(a) + double(b));
}

}  // namespace

struct DivergenceProjector::Impl {
    Grid grid;
    ProjectionOptions options;
    detail::OpenFaces open;
    detail::SliceExecutor exec;
    detail::PoissonSolver solver;
    Faces f;
    std::vector<double> rhs, phi;

    Impl(const Grid& g, const ProjectionOptions& o)
        : grid(g),
          options(o),
          open(detail::open_faces(o.boundaries)),
          exec(o.threads),
          solver(g.dims, o.boundaries, exec),
          f(g.dims),
          rhs(g.voxel_count()),
          phi(g.voxel_count()) {}

    ProjectionResult project(Frame& frame);
};

namespace {
const Grid& checked_setup(const Grid& grid, const ProjectionOptions& options) {
    grid.validate();
    check_options(options);
    detail::check_poisson_setup("projection", grid.dims, options.boundaries);
    return grid;
}
void require_state(bool alive) {
    if (!alive) throw Error("projection: projector used after being moved from");
}
}  // namespace

DivergenceProjector::DivergenceProjector(const Grid& grid, const ProjectionOptions& options)
    : impl_(std::make_unique<Impl>(checked_setup(grid, options), options)) {}
DivergenceProjector::~DivergenceProjector() = default;
DivergenceProjector::DivergenceProjector(DivergenceProjector&&) noexcept = default;
DivergenceProjector& DivergenceProjector::operator=(DivergenceProjector&&) noexcept = default;

ProjectionResult DivergenceProjector::project(Frame& frame) {
    require_state(bool(impl_));
    validate_frame(impl_->grid, frame, "projection: frame");
    return impl_->project(frame);
}

const Grid& DivergenceProjector::grid() const {
    require_state(bool(impl_));
    return impl_->grid;
}

const ProjectionOptions& DivergenceProjector::options() const {
    require_state(bool(impl_));
    return impl_->options;
}

ProjectionResult project_divergence_free(const Grid& grid, Frame& frame, const ProjectionOptions& options) {
    return DivergenceProjector(grid, options).project(frame);
}

ProjectionResult DivergenceProjector::Impl::project(Frame& frame) {
    const glm::ivec3 n = grid.dims;
    const std::size_t cells = grid.voxel_count();
    const auto velocity = [&](int i, int j, int k) -> const glm::vec3& { return frame[grid.index(i, j, k)]; };

    // 1. Cell-centred velocities to faces; each task writes one slice of u and v, or one layer of w.
    exec.for_each(n.z, cells, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i <= n.x; ++i)
                f.u[f.iu(i, j, k)] = face_value(i - 1, n.x, velocity(std::max(i - 1, 0), j, k).x,
                                                velocity(std::min(i, n.x - 1), j, k).x, open[0], open[1]);
        for (int j = 0; j <= n.y; ++j)
            for (int i = 0; i < n.x; ++i)
                f.v[f.iv(i, j, k)] = face_value(j - 1, n.y, velocity(i, std::max(j - 1, 0), k).y,
                                                velocity(i, std::min(j, n.y - 1), k).y, open[2], open[3]);
    });
    exec.for_each(n.z + 1, cells, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i)
                f.w[f.iw(i, j, k)] = face_value(k - 1, n.z, velocity(i, j, std::max(k - 1, 0)).z,
                                                velocity(i, j, std::min(k, n.z - 1)).z, open[4], open[5]);
    });

    // 2. Right-hand side: minus each cell's net outflow; and the divergence before.
    std::fill(phi.begin(), phi.end(), 0.0);  // no warm start: each frame's result is its own
    const double outflow2_before = exec.sum(n.z, cells, [&](int k) {
        double part = 0.0;
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const double q = f.outflow(i, j, k);
                rhs[grid.index(i, j, k)] = -q;
                part += q * q;
            }
        return part;
    });

    // 3. The pressure.
    const PressureSolver::Result solved = solver.solve(phi, rhs, options.tolerance, options.max_iterations);

    // 4. The correction of each face: the pressure difference across it, 0 beyond an open face;
    //    walls are not corrected. gx(i, j, k) is that of x-face i (between cells i - 1 and i).
    const auto p = [&](int i, int j, int k) { return phi[grid.index(i, j, k)]; };
    const auto gx = [&](int i, int j, int k) {
        if ((i == 0 && !open[0]) || (i == n.x && !open[1])) return 0.0;
        return (i < n.x ? p(i, j, k) : 0.0) - (i > 0 ? p(i - 1, j, k) : 0.0);
    };
    const auto gy = [&](int i, int j, int k) {
        if ((j == 0 && !open[2]) || (j == n.y && !open[3])) return 0.0;
        return (j < n.y ? p(i, j, k) : 0.0) - (j > 0 ? p(i, j - 1, k) : 0.0);
    };
    const auto gz = [&](int i, int j, int k) {
        if ((k == 0 && !open[4]) || (k == n.z && !open[5])) return 0.0;
        return (k < n.z ? p(i, j, k) : 0.0) - (k > 0 ? p(i, j, k - 1) : 0.0);
    };
    exec.for_each(n.z, cells, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i <= n.x; ++i) f.u[f.iu(i, j, k)] -= gx(i, j, k);
        for (int j = 0; j <= n.y; ++j)
            for (int i = 0; i < n.x; ++i) f.v[f.iv(i, j, k)] -= gy(i, j, k);
    });
    exec.for_each(n.z + 1, cells, [&](int k) {
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) f.w[f.iw(i, j, k)] -= gz(i, j, k);
    });

    // 5. The divergence after; each cell takes the mean of its two faces' corrections per axis.
    const double outflow2_after = exec.sum(n.z, cells, [&](int k) {
        double part = 0.0;
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const double q = f.outflow(i, j, k);
                part += q * q;
                glm::vec3& c = frame[grid.index(i, j, k)];
                c = glm::vec3(float(double(c.x) - 0.5 * (gx(i, j, k) + gx(i + 1, j, k))),
                              float(double(c.y) - 0.5 * (gy(i, j, k) + gy(i, j + 1, k))),
                              float(double(c.z) - 0.5 * (gz(i, j, k) + gz(i, j, k + 1))));
            }
        return part;
    });

    ProjectionResult result;
    result.iterations = solved.iterations;
    result.relative_residual = solved.relative_residual;
    result.converged = solved.relative_residual <= options.tolerance;
    const double to_divergence = 1.0 / (std::sqrt(double(cells)) * grid.voxel_size);
    result.mac_divergence_before = std::sqrt(outflow2_before) * to_divergence;
    result.mac_divergence_after = std::sqrt(outflow2_after) * to_divergence;
    return result;
}

}  // namespace loopfield
