#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "loopfield/error.hpp"
#include "loopfield/projection.hpp"
#include "../central_difference.hpp"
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
    for (std::size_t f = 0; f < o.faces.faces.size(); ++f) {
        const FaceFlow flow = o.faces.faces[f];
        if (flow != FaceFlow::keep && flow != FaceFlow::open && flow != FaceFlow::closed)
            throw Error(std::string("projection: face ") + to_string(Face(f)) + " has condition " +
                        std::to_string(int(flow)) + ", not keep, open or closed");
    }
}

}  // namespace

const char* to_string(FaceFlow flow) {
    switch (flow) {
        case FaceFlow::keep: return "keep";
        case FaceFlow::open: return "open";
        case FaceFlow::closed: return "closed";
    }
    return "?";
}

FaceFlow face_flow_from_string(const std::string& text) {
    for (FaceFlow f : {FaceFlow::keep, FaceFlow::open, FaceFlow::closed})
        if (text == to_string(f)) return f;
    throw Error("face condition '" + text + "' is not keep, open or closed");
}

std::string describe(const FaceFlows& flows) {
    if (flows == FaceFlows::all(flows.faces[0])) return to_string(flows.faces[0]);
    std::string s;
    for (std::size_t f = 0; f < flows.faces.size(); ++f) {
        if (f) s += ", ";
        s += std::string(to_string(Face(f))) + " " + to_string(flows.faces[f]);
    }
    return s;
}

FaceFlows face_flows_from_string(const std::string& text) {
    // Comma-separated items, each "condition" or describe()'s "face condition".
    std::vector<std::vector<std::string>> items(1);
    std::string word;
    for (char c : text + ",") {
        if (c == ',' || c == ' ') {
            if (!word.empty()) items.back().push_back(word);
            word.clear();
            if (c == ',') items.emplace_back();
        } else {
            word += c;
        }
    }
    items.pop_back();
    if (items.size() != 1 && items.size() != 6)
        throw Error("face conditions '" + text + "': give one for all faces or six, for -x, +x, -y, +y, -z, +z; got " +
                    std::to_string(items.size()));
    FaceFlows flows;
    for (std::size_t f = 0; f < items.size(); ++f) {
        const std::vector<std::string>& item = items[f];
        const bool labelled = item.size() == 2;
        if (item.empty() || item.size() > 2 || (labelled && (items.size() != 6 || item[0] != to_string(Face(f)))))
            throw Error("face conditions '" + text + "': item " + std::to_string(f + 1) + " is not '" +
                        (items.size() == 6 ? std::string(to_string(Face(f))) + " " : std::string()) +
                        "keep|open|closed'");
        flows.faces[f] = face_flow_from_string(item.back());
    }
    return items.size() == 1 ? FaceFlows::all(flows.faces[0]) : flows;
}

// The projection solves A lambda = D v with A = D P D^T (projection.hpp) by conjugate gradients.
// Inside the grid, A is the central difference's wide Laplacian: (2 lambda_e - lambda_{e-2} -
// lambda_{e+2}) / 4h^2 along each axis, which couples only cells of the same parity on every axis.
// On each of the eight parity classes it is the compact 7-point Laplacian at spacing 2h, so the
// preconditioner is one multigrid V-cycle per class; only the one-sided rows at the faces couple
// the classes, and the preconditioner leaves those out.
struct DivergenceProjector::Impl {
    struct ParityClass {
        glm::ivec3 first, dims;  // its first cell, every other cell along each axis from there
        std::unique_ptr<detail::Multigrid> multigrid;
        std::vector<double> r, z;
    };

    /// The transpose's terms at coordinate i of one axis: the cells e whose derivative reads
    /// component `axis` at i, with the coefficient it reads it with (none where the component is
    /// not free).
    struct TransposeTerms {
        int count = 0;
        int cell[3];
        double coefficient[3];
    };

    Grid grid;
    ProjectionOptions options;
    detail::SliceExecutor exec;
    std::array<std::vector<detail::DerivativeStencil>, 3> derivative;  // per axis, per coordinate
    std::array<std::vector<TransposeTerms>, 3> transposed;            // per axis, per coordinate
    std::vector<ParityClass> classes;
    std::vector<double> lambda, best, r, z, p, q;  // per cell
    std::vector<double> t;                         // per voxel and component: P D^T of something

    Impl(const Grid& g, const ProjectionOptions& o);

    ProjectionResult project(Frame& frame);

    /// The condition of the face at coordinate i of an axis, if voxels there are on one (an axis of
    /// one voxel takes no derivative, so it has no faces).
    const FaceFlow* face_at(int axis, int i) const {
        if (grid.dims[axis] < 2) return nullptr;
        if (i == 0) return &options.faces.faces[std::size_t(2 * axis)];
        if (i == grid.dims[axis] - 1) return &options.faces.faces[std::size_t(2 * axis + 1)];
        return nullptr;
    }
    /// Whether the correction may change velocity component `axis` at coordinate i along it: not
    /// the normal component of a voxel on a closed face.
    bool free(int axis, int i) const {
        const FaceFlow* face = face_at(axis, i);
        return !face || *face != FaceFlow::closed;
    }
    /// Calls f(voxel index) for every voxel at coordinate i of `axis` (the layer of a face).
    template <class F>
    void each_in_layer(int axis, int i, F&& f) const {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // the layer's own two axes
        glm::ivec3 p;
        p[axis] = i;
        for (p[w] = 0; p[w] < grid.dims[w]; ++p[w])
            for (p[u] = 0; p[u] < grid.dims[u]; ++p[u]) f(grid.index(p.x, p.y, p.z));
    }
    /// Removes from each kept face's normal component of `out` (a correction) its mean over the
    /// face, so that the correction leaves the face's flux as it was.
    void keep_face_fluxes(std::vector<double>& out) const;
    /// The voxel index stride of each axis.
    std::size_t stride(int axis) const {
        return axis == 0 ? 1 : axis == 1 ? std::size_t(grid.dims.x) : std::size_t(grid.dims.x) * std::size_t(grid.dims.y);
    }
    /// out = D v on every cell (central_difference.hpp), v three doubles per voxel.
    void divergence(const std::vector<double>& v, std::vector<double>& out);
    /// out = P D^T in: the transpose of D, on the free components only (0 on the others).
    void transpose(const std::vector<double>& in, std::vector<double>& out);
    /// q = A x; returns x . q.
    double apply(const std::vector<double>& x, std::vector<double>& out);
    /// z = M^-1 r: a V-cycle on each parity class.
    void precondition();
    double dot(const std::vector<double>& a, const std::vector<double>& b);
};

DivergenceProjector::Impl::Impl(const Grid& g, const ProjectionOptions& o)
    : grid(g), options(o), exec(o.threads), lambda(g.voxel_count()), best(lambda.size()), r(lambda.size()),
      z(lambda.size()), p(lambda.size()), q(lambda.size()), t(3 * lambda.size()) {
    const glm::ivec3 n = g.dims;
    for (int axis = 0; axis < 3; ++axis) {
        for (int e = 0; e < n[axis]; ++e) derivative[axis].push_back(detail::derivative_stencil(e, n[axis], g.voxel_size));
        for (int i = 0; i < n[axis]; ++i) {
            TransposeTerms terms;
            if (free(axis, i))
                for (int e = std::max(0, i - 1); e <= std::min(n[axis] - 1, i + 1); ++e) {
                    const detail::DerivativeStencil& d = derivative[axis][std::size_t(e)];
                    const double coefficient = (i == d.hi ? d.weight : 0.0) - (i == d.lo ? d.weight : 0.0);
                    if (coefficient == 0.0) continue;
                    terms.cell[terms.count] = e;
                    terms.coefficient[terms.count++] = coefficient;
                }
            transposed[axis].push_back(terms);
        }
    }
    // Dirichlet faces all round keep each V-cycle positive definite (walls all round would make it
    // singular), whatever the faces keep; an axis of one cell takes no derivative, so has no face.
    detail::OpenFaces open{};
    for (int axis = 0; axis < 3; ++axis) open[std::size_t(2 * axis)] = open[std::size_t(2 * axis + 1)] = n[axis] > 1;
    for (int pz = 0; pz < 2; ++pz)
        for (int py = 0; py < 2; ++py)
            for (int px = 0; px < 2; ++px) {
                const glm::ivec3 first(px, py, pz), dims = (n - first + 1) / 2;
                if (std::min({dims.x, dims.y, dims.z}) < 1) continue;
                ParityClass c{first, dims, std::make_unique<detail::Multigrid>(dims, open, exec), {}, {}};
                const std::size_t count = std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
                c.r.resize(count);
                c.z.resize(count);
                classes.push_back(std::move(c));
            }
}

void DivergenceProjector::Impl::divergence(const std::vector<double>& v, std::vector<double>& out) {
    const glm::ivec3 n = grid.dims;
    const std::size_t sy = stride(1), sz = stride(2);
    exec.for_each(n.z, grid.voxel_count(), [&](int k) {
        const detail::DerivativeStencil& dz = derivative[2][std::size_t(k)];
        for (int j = 0; j < n.y; ++j) {
            const detail::DerivativeStencil& dy = derivative[1][std::size_t(j)];
            const std::size_t row = std::size_t(j) * sy + std::size_t(k) * sz;
            const double* y_hi = v.data() + 3 * (std::size_t(dy.hi) * sy + std::size_t(k) * sz) + 1;
            const double* y_lo = v.data() + 3 * (std::size_t(dy.lo) * sy + std::size_t(k) * sz) + 1;
            const double* z_hi = v.data() + 3 * (std::size_t(j) * sy + std::size_t(dz.hi) * sz) + 2;
            const double* z_lo = v.data() + 3 * (std::size_t(j) * sy + std::size_t(dz.lo) * sz) + 2;
            const double* x_row = v.data() + 3 * row;
            for (int i = 0; i < n.x; ++i) {
                const detail::DerivativeStencil& dx = derivative[0][std::size_t(i)];
                const std::size_t x3 = 3 * std::size_t(i);
                out[row + std::size_t(i)] = (x_row[3 * std::size_t(dx.hi)] - x_row[3 * std::size_t(dx.lo)]) * dx.weight +
                                            (y_hi[x3] - y_lo[x3]) * dy.weight + (z_hi[x3] - z_lo[x3]) * dz.weight;
            }
        }
    });
}

void DivergenceProjector::Impl::transpose(const std::vector<double>& in, std::vector<double>& out) {
    const glm::ivec3 n = grid.dims;
    const std::size_t sy = stride(1), sz = stride(2);
    exec.for_each(n.z, grid.voxel_count(), [&](int k) {
        const TransposeTerms& tz = transposed[2][std::size_t(k)];
        for (int j = 0; j < n.y; ++j) {
            const TransposeTerms& ty = transposed[1][std::size_t(j)];
            const std::size_t row = std::size_t(j) * sy + std::size_t(k) * sz;
            const double* x_row = in.data() + row;
            double* o = out.data() + 3 * row;
            for (int i = 0; i < n.x; ++i) {
                const TransposeTerms& tx = transposed[0][std::size_t(i)];
                double x = 0.0, y = 0.0, z = 0.0;
                for (int m = 0; m < tx.count; ++m) x += tx.coefficient[m] * x_row[tx.cell[m]];
                for (int m = 0; m < ty.count; ++m)
                    y += ty.coefficient[m] * in[std::size_t(i) + std::size_t(ty.cell[m]) * sy + std::size_t(k) * sz];
                for (int m = 0; m < tz.count; ++m)
                    z += tz.coefficient[m] * in[std::size_t(i) + std::size_t(j) * sy + std::size_t(tz.cell[m]) * sz];
                o[3 * std::size_t(i)] = x;
                o[3 * std::size_t(i) + 1] = y;
                o[3 * std::size_t(i) + 2] = z;
            }
        }
    });
    keep_face_fluxes(out);
}

void DivergenceProjector::Impl::keep_face_fluxes(std::vector<double>& out) const {
    const glm::ivec3 n = grid.dims;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int i = side ? n[axis] - 1 : 0;
            const FaceFlow* face = face_at(axis, i);
            if (!face || *face != FaceFlow::keep) continue;
            const std::size_t c = std::size_t(axis);
            double sum = 0.0;
            each_in_layer(axis, i, [&](std::size_t v) { sum += out[3 * v + c]; });
            const double mean = sum / (double(n[(axis + 1) % 3]) * double(n[(axis + 2) % 3]));
            each_in_layer(axis, i, [&](std::size_t v) { out[3 * v + c] -= mean; });
        }
}

double DivergenceProjector::Impl::apply(const std::vector<double>& x, std::vector<double>& out) {
    transpose(x, t);
    divergence(t, out);
    return dot(x, out);
}

double DivergenceProjector::Impl::dot(const std::vector<double>& a, const std::vector<double>& b) {
    const std::size_t slice = std::size_t(grid.dims.x) * std::size_t(grid.dims.y);
    return exec.sum(grid.dims.z, grid.voxel_count(), [&](int k) {
        double s = 0.0;
        for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) s += a[c] * b[c];
        return s;
    });
}

void DivergenceProjector::Impl::precondition() {
    for (ParityClass& c : classes) {
        const glm::ivec3 m = c.dims;
        const auto each = [&](auto&& f) {
            exec.for_each(m.z, c.r.size(), [&](int k) {
                for (int j = 0; j < m.y; ++j)
                    for (int i = 0; i < m.x; ++i) {
                        const std::size_t sub = std::size_t(i) + std::size_t(m.x) * (std::size_t(j) + std::size_t(m.y) * std::size_t(k));
                        f(sub, grid.index(c.first.x + 2 * i, c.first.y + 2 * j, c.first.z + 2 * k));
                    }
            });
        };
        each([&](std::size_t sub, std::size_t cell) { c.r[sub] = r[cell]; });
        c.multigrid->apply(c.r, c.z);
        each([&](std::size_t sub, std::size_t cell) { z[cell] = c.z[sub]; });
    }
}

namespace {
const Grid& checked_setup(const Grid& grid, const ProjectionOptions& options) {
    grid.validate();
    check_options(options);
    if (double(grid.voxel_count()) > double(SIZE_MAX / 128)) throw Error("projection: too many voxels for memory");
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
    const std::size_t voxels = grid.voxel_count();
    // A closed face carries nothing: its border voxels' normal component is 0 before and after.
    for (int axis = 0; axis < 3; ++axis)
        for (const int i : {0, n[axis] - 1})
            if (!free(axis, i)) each_in_layer(axis, i, [&](std::size_t v) { frame[v][axis] = 0.0f; });
    // b = D v, the divergence to remove, kept in r (the residual of lambda = 0).
    for (std::size_t v = 0; v < voxels; ++v)
        for (int a = 0; a < 3; ++a) t[3 * v + std::size_t(a)] = double(frame[v][a]);
    divergence(t, r);
    const double b2 = dot(r, r);
    ProjectionResult result;
    const double to_rms = 1.0 / std::sqrt(double(voxels));
    result.divergence_before = std::sqrt(b2) * to_rms;
    result.divergence_after = result.divergence_before;
    if (b2 == 0.0) return result;

    // Preconditioned CG from lambda = 0. CG's residual need not fall at every step, so the best
    // lambda seen is kept, and the solve stops once it has not improved for a while (rounding).
    constexpr int kPatience = 50;
    std::fill(lambda.begin(), lambda.end(), 0.0);
    std::fill(best.begin(), best.end(), 0.0);
    double best_r2 = b2, r2 = b2;
    int since_best = 0;
    precondition();
    p = z;
    double sigma = dot(z, r);
    const double target = options.tolerance * options.tolerance * b2;
    for (int it = 1; it <= options.max_iterations && best_r2 > target && since_best < kPatience; ++it) {
        const double pq = apply(p, q);
        if (!(pq > 0.0)) break;
        const double alpha = sigma / pq;
        const std::size_t slice = std::size_t(n.x) * std::size_t(n.y);
        r2 = exec.sum(n.z, voxels, [&](int k) {
            double part = 0.0;
            for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) {
                lambda[c] += alpha * p[c];
                r[c] -= alpha * q[c];
                part += r[c] * r[c];
            }
            return part;
        });
        result.iterations = it;
        if (r2 < best_r2) {
            best_r2 = r2;
            best = lambda;
            since_best = 0;
        } else {
            ++since_best;
        }
        precondition();
        const double sigma_next = dot(z, r);
        const double beta = sigma_next / sigma;
        sigma = sigma_next;
        exec.for_each(n.z, voxels, [&](int k) {
            for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) p[c] = z[c] + beta * p[c];
        });
    }
    // v - P D^T lambda.
    transpose(best, t);
    for (std::size_t v = 0; v < voxels; ++v)
        frame[v] = glm::vec3(float(double(frame[v].x) - t[3 * v]), float(double(frame[v].y) - t[3 * v + 1]),
                             float(double(frame[v].z) - t[3 * v + 2]));
    result.relative_residual = std::sqrt(best_r2 / b2);
    result.converged = result.relative_residual <= options.tolerance;
    result.divergence_after = std::sqrt(best_r2) * to_rms;
    return result;
}

}  // namespace loopfield
