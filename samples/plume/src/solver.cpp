// The plume solver: one substep is advect -> cool/fade -> source -> buoyancy and vorticity confinement
// -> walls -> pressure projection. See plume.hpp for the model and boundary conditions.
#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "advect.hpp"
#include "field3.hpp"
#include "loopfield/plume.hpp"
#include "loopfield/projection.hpp"
#include "noise.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace plume {

using detail::AdvectedSet;
using detail::Field3;
using detail::MacVelocity;

namespace {

/// Neighbours for a centred difference along one axis, one-sided at the ends: (lo, hi, spacing in cells).
struct Stencil {
    int lo, hi;
    float span;
};
Stencil stencil(int i, int count) {
    const int lo = std::max(i - 1, 0), hi = std::min(i + 1, count - 1);
    return {lo, hi, float(hi - lo)};
}

/// Closed side walls and floor, open top.
PressureBoundaries plume_boundaries() {
    PressureBoundaries b = PressureBoundaries::all(Boundary::neumann);
    b[Face::z_max] = Boundary::dirichlet;
    return b;
}

// Per-slice partial sums of a frame's statistics, added in slice order.
struct SliceSums {
    double speed = 0, kinetic = 0, fluctuation = 0, gradient2 = 0, centered_div2 = 0, mac_div2 = 0, smoke = 0;
    double max_speed = 0, max_temperature = 0;
};

}  // namespace

struct Solver::Impl {
    PlumeParams params;
    Grid grid;
    glm::ivec3 n;
    double h;
    detail::SliceExecutor exec;
    PressureSolver pressure;  // loopfield's core MGPCG, on its own threads
    detail::Advector advector;
    detail::SourceNoise noise;

    MacVelocity velocity, velocity_next;
    Field3 temperature, density, temperature_next, density_next;  // nz + 1 layers: the top one is ambient (0)
    std::vector<double> phi, rhs;
    std::vector<glm::vec3> centre, vorticity, confinement;
    std::vector<float> vorticity_norm;
    std::vector<glm::ivec2> source_columns;
    int source_layers = 1;

    Frame current, running_mean;
    int frames_done = 0;
    double time = 0.0;
    double injected = 0.0;  // smoke added during the current frame

    explicit Impl(const PlumeParams& p)
        : params((validate(p), p)),
          grid{p.dims, glm::dvec3(0.0), p.voxel_size},
          n(p.dims),
          h(p.voxel_size),
          exec(p.threads),
          pressure(p.dims, plume_boundaries(), p.threads),
          advector(p.advection, p.dims),
          noise(p.seed, p.noise_scale * double(std::min(p.dims.x, p.dims.y)) * p.voxel_size, p.noise_period),
          velocity(p.dims),
          velocity_next(p.dims),
          temperature({n.x, n.y, n.z + 1}),
          density({n.x, n.y, n.z + 1}),
          temperature_next({n.x, n.y, n.z + 1}),
          density_next({n.x, n.y, n.z + 1}) {
        const std::size_t cells = grid.voxel_count();
        phi.assign(cells, 0.0);
        rhs.assign(cells, 0.0);
        centre.assign(cells, glm::vec3(0.0f));
        vorticity.assign(cells, glm::vec3(0.0f));
        confinement.assign(cells, glm::vec3(0.0f));
        vorticity_norm.assign(cells, 0.0f);
        current.assign(cells, glm::vec3(0.0f));
        source_columns = source_disc(p);
        source_layers = source_layer_count(p);
    }

    static std::vector<glm::ivec2> source_disc(const PlumeParams& p) {
        const double radius = p.source_radius * double(std::min(p.dims.x, p.dims.y));
        std::vector<glm::ivec2> columns;
        for (int j = 0; j < p.dims.y; ++j)
            for (int i = 0; i < p.dims.x; ++i) {
                const double dx = i + 0.5 - 0.5 * p.dims.x, dy = j + 0.5 - 0.5 * p.dims.y;
                if (dx * dx + dy * dy <= radius * radius) columns.push_back({i, j});
            }
        return columns;
    }
    static int source_layer_count(const PlumeParams& p) {
        return std::max(1, int(std::lround(p.source_height * p.dims.z)));
    }

    std::size_t cell(int i, int j, int k) const { return grid.index(i, j, k); }

    int substeps_for_frame() const {
        const auto largest = [&](const Field3& f) {
            const std::size_t slice = std::size_t(f.n.x) * f.n.y;
            return exec.max(f.n.z, [&](int k) {
                float m = 0.0f;
                for (std::size_t c = slice * k, e = c + slice; c < e; ++c) m = std::max(m, std::abs(f.v[c]));
                return double(m);
            });
        };
        const double mu = largest(velocity.u), mv = largest(velocity.v), mw = largest(velocity.w);
        const double bound = std::max(std::sqrt(mu * mu + mv * mv + mw * mw),
                                      params.source_speed * (1.0 + params.turbulence));
        const double cells_per_frame = bound / params.fps / h;
        const int steps = int(std::ceil(cells_per_frame / params.max_cfl));
        return std::min(std::max(steps, 1), params.max_substeps);
    }

    void advect(double dt) {
        const float dt_cells = float(dt / h);
        advector.set_velocity(velocity, exec);
        advector.advect(AdvectedSet{{&velocity.u}, {&velocity_next.u}, MacVelocity::u_offset(), velocity.u.n},
                        dt_cells, exec);
        advector.advect(AdvectedSet{{&velocity.v}, {&velocity_next.v}, MacVelocity::v_offset(), velocity.v.n},
                        dt_cells, exec);
        advector.advect(AdvectedSet{{&velocity.w}, {&velocity_next.w}, MacVelocity::w_offset(), velocity.w.n},
                        dt_cells, exec);
        advector.advect(AdvectedSet{{&temperature, &density}, {&temperature_next, &density_next}, glm::vec3(0.5f), n},
                        dt_cells, exec);
        std::swap(velocity, velocity_next);
        std::swap(temperature, temperature_next);
        std::swap(density, density_next);
    }

    void cool_fade_and_drag(double dt) {
        const float cool = float(std::exp(-params.cooling * dt)), fade = float(std::exp(-params.smoke_fade * dt));
        const std::size_t slice = std::size_t(n.x) * n.y;
        exec.for_each(n.z, [&](int k) {
            for (std::size_t c = slice * k, e = c + slice; c < e; ++c) {
                temperature.v[c] *= cool;
                density.v[c] *= fade;
            }
        });
        const float damp = float(std::exp(-params.drag * dt));
        for (Field3* f : {&velocity.u, &velocity.v, &velocity.w}) {
            const std::size_t face_slice = std::size_t(f->n.x) * f->n.y;
            exec.for_each(f->n.z, [&](int k) {
                for (std::size_t c = face_slice * k, e = c + face_slice; c < e; ++c) f->v[c] *= damp;
            });
        }
    }

    /// Imposes the source's temperature and smoke (never lowering either) at time t.
    void inject_scalars(double t) {
        const double scale = params.source_temperature, a = params.turbulence;
        for (const glm::ivec2& col : source_columns) {
            const double x = (col.x + 0.5) * h, y = (col.y + 0.5) * h;
            const float hot = float(std::max(0.0, scale * (1.0 + a * noise(0, x, y, t))));
            for (int k = 0; k < source_layers; ++k) {
                const std::size_t c = cell(col.x, col.y, k);
                temperature.v[c] = std::max(temperature.v[c], hot);
                const float before = density.v[c];
                density.v[c] = std::max(before, float(params.source_density));
                injected += double(density.v[c] - before) * h * h * h;
            }
        }
    }

    /// Imposes the source's upward jet and a horizontal jitter of it at time t.
    void inject_velocity(double t) {
        const double speed = params.source_speed, a = params.turbulence;
        for (const glm::ivec2& col : source_columns) {
            const double x = (col.x + 0.5) * h, y = (col.y + 0.5) * h;
            const float up = float(speed * (1.0 + a * noise(1, x, y, t)));
            const float jitter_x = float(0.5 * speed * a * noise(2, x, y, t));
            const float jitter_y = float(0.5 * speed * a * noise(3, x, y, t));
            for (int k = 0; k < source_layers; ++k) {
                velocity.w(col.x, col.y, k + 1) = up;
                if (col.x > 0) velocity.u(col.x, col.y, k) = jitter_x;
                if (col.y > 0) velocity.v(col.x, col.y, k) = jitter_y;
            }
        }
    }

    void add_buoyancy(double dt) {
        const float lift = float(params.buoyancy * dt), weight = float(params.smoke_weight * dt);
        // z-faces 1..nz; the top face sees the ambient ghost layer above.
        exec.for_each(n.z, [&](int km1) {
            const int k = km1 + 1;
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    const float t = 0.5f * (temperature(i, j, k - 1) + temperature(i, j, k));
                    const float d = 0.5f * (density(i, j, k - 1) + density(i, j, k));
                    velocity.w(i, j, k) += lift * t - weight * d;
                }
        });
    }

    /// Fedkiw, Stam and Jensen's vorticity confinement: force eps * h * (N x omega), N = grad|omega| / |grad|omega||.
    void add_vorticity_confinement(double dt) {
        if (params.vorticity == 0.0) return;
        average_to_centres(velocity, centre, exec);
        const float inv_h = float(1.0 / h);
        exec.for_each(n.z, [&](int k) {
            const Stencil sz = stencil(k, n.z);
            for (int j = 0; j < n.y; ++j) {
                const Stencil sy = stencil(j, n.y);
                for (int i = 0; i < n.x; ++i) {
                    const Stencil sx = stencil(i, n.x);
                    const glm::vec3 dx = (centre[cell(sx.hi, j, k)] - centre[cell(sx.lo, j, k)]) * (inv_h / sx.span);
                    const glm::vec3 dy = (centre[cell(i, sy.hi, k)] - centre[cell(i, sy.lo, k)]) * (inv_h / sy.span);
                    const glm::vec3 dz = (centre[cell(i, j, sz.hi)] - centre[cell(i, j, sz.lo)]) * (inv_h / sz.span);
                    const glm::vec3 w(dy.z - dz.y, dz.x - dx.z, dx.y - dy.x);
                    vorticity[cell(i, j, k)] = w;
                    vorticity_norm[cell(i, j, k)] = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
                }
            }
        });
        const float strength = float(params.vorticity * h);
        exec.for_each(n.z, [&](int k) {
            const Stencil sz = stencil(k, n.z);
            for (int j = 0; j < n.y; ++j) {
                const Stencil sy = stencil(j, n.y);
                for (int i = 0; i < n.x; ++i) {
                    const Stencil sx = stencil(i, n.x);
                    glm::vec3 g((vorticity_norm[cell(sx.hi, j, k)] - vorticity_norm[cell(sx.lo, j, k)]) / sx.span,
                                (vorticity_norm[cell(i, sy.hi, k)] - vorticity_norm[cell(i, sy.lo, k)]) / sy.span,
                                (vorticity_norm[cell(i, j, sz.hi)] - vorticity_norm[cell(i, j, sz.lo)]) / sz.span);
                    const float len = std::sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
                    g = len > 1e-12f ? g / len : glm::vec3(0.0f);
                    const glm::vec3& w = vorticity[cell(i, j, k)];
                    confinement[cell(i, j, k)] =
                        strength * glm::vec3(g.y * w.z - g.z * w.y, g.z * w.x - g.x * w.z, g.x * w.y - g.y * w.x);
                }
            }
        });
        const float half_dt = float(0.5 * dt);
        exec.for_each(n.z, [&](int k) {
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    const glm::vec3& f = confinement[cell(i, j, k)];
                    if (i > 0) velocity.u(i, j, k) += half_dt * (f.x + confinement[cell(i - 1, j, k)].x);
                    if (j > 0) velocity.v(i, j, k) += half_dt * (f.y + confinement[cell(i, j - 1, k)].y);
                    if (k > 0) velocity.w(i, j, k) += half_dt * (f.z + confinement[cell(i, j, k - 1)].z);
                }
        });
    }

    /// Closed side walls and floor: no flow through them.
    void close_walls() {
        exec.for_each(n.z, [&](int k) {
            for (int j = 0; j < n.y; ++j) {
                velocity.u(0, j, k) = 0.0f;
                velocity.u(n.x, j, k) = 0.0f;
            }
            for (int i = 0; i < n.x; ++i) {
                velocity.v(i, 0, k) = 0.0f;
                velocity.v(i, n.y, k) = 0.0f;
            }
        });
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) velocity.w(i, j, 0) = 0.0f;
    }

    /// Net outflow of cell (i, j, k), in velocity units (the discrete divergence times h).
    float outflow(int i, int j, int k) const {
        return velocity.u(i + 1, j, k) - velocity.u(i, j, k) + velocity.v(i, j + 1, k) - velocity.v(i, j, k) +
               velocity.w(i, j, k + 1) - velocity.w(i, j, k);
    }

    PressureSolver::Result project() {
        exec.for_each(n.z, [&](int k) {
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) rhs[cell(i, j, k)] = -double(outflow(i, j, k));
        });
        const auto result = pressure.solve(phi, rhs, params.pcg_tolerance, params.pcg_max_iterations);
        // Subtract the gradient of phi on every open face; phi = 0 in the ghost layer above the top.
        exec.for_each(n.z, [&](int k) {
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    const double p = phi[cell(i, j, k)];
                    if (i > 0) velocity.u(i, j, k) -= float(p - phi[cell(i - 1, j, k)]);
                    if (j > 0) velocity.v(i, j, k) -= float(p - phi[cell(i, j - 1, k)]);
                    if (k > 0) velocity.w(i, j, k) -= float(p - phi[cell(i, j, k - 1)]);
                    if (k == n.z - 1) velocity.w(i, j, k + 1) -= float(0.0 - p);
                }
        });
        return result;
    }

    FrameStats advance_frame() {
        FrameStats stats;
        stats.frame = frames_done;
        stats.substeps = substeps_for_frame();
        const double dt = 1.0 / params.fps / stats.substeps;
        injected = 0.0;
        for (int s = 0; s < stats.substeps; ++s) {
            advect(dt);
            cool_fade_and_drag(dt);
            time += dt;
            inject_scalars(time);
            add_buoyancy(dt);
            add_vorticity_confinement(dt);
            inject_velocity(time);
            close_walls();
            const auto solved = project();
            stats.pcg_iterations = std::max(stats.pcg_iterations, solved.iterations);
            stats.pcg_residual = std::max(stats.pcg_residual, solved.relative_residual);
        }
        ++frames_done;
        stats.time = time;
        stats.smoke_injected = injected;
        measure(stats);
        return stats;
    }

    /// Fills the statistics of the current state and the output frame; updates the running mean.
    void measure(FrameStats& stats) {
        average_to_centres(velocity, current, exec);
        if (running_mean.empty()) running_mean = current;
        const float blend = float(1.0 / params.fluctuation_window);
        const double inv_2h = 0.5 / h;
        std::vector<SliceSums> part(std::size_t(n.z));
        exec.for_each(n.z, [&](int k) {
            SliceSums& s = part[std::size_t(k)];
            for (int j = 0; j < n.y; ++j)
                for (int i = 0; i < n.x; ++i) {
                    const std::size_t c = cell(i, j, k);
                    const glm::vec3 u = current[c];
                    const double speed = std::sqrt(double(u.x) * u.x + double(u.y) * u.y + double(u.z) * u.z);
                    s.speed += speed;
                    s.max_speed = std::max(s.max_speed, speed);
                    s.kinetic += 0.5 * speed * speed;
                    const glm::vec3 d = u - running_mean[c];
                    s.fluctuation += 0.5 * (double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z);
                    running_mean[c] += blend * d;
                    const double div = double(outflow(i, j, k)) / h;
                    s.mac_div2 += div * div;
                    s.smoke += double(density(i, j, k)) * h * h * h;
                    s.max_temperature = std::max(s.max_temperature, double(temperature(i, j, k)));
                    if (i == 0 || j == 0 || k == 0 || i == n.x - 1 || j == n.y - 1 || k == n.z - 1) continue;
                    const glm::dvec3 dx = glm::dvec3(current[c + 1] - current[c - 1]) * inv_2h;
                    const glm::dvec3 dy = glm::dvec3(current[cell(i, j + 1, k)] - current[cell(i, j - 1, k)]) * inv_2h;
                    const glm::dvec3 dz = glm::dvec3(current[cell(i, j, k + 1)] - current[cell(i, j, k - 1)]) * inv_2h;
                    s.gradient2 += glm::dot(dx, dx) + glm::dot(dy, dy) + glm::dot(dz, dz);
                    const double cdiv = dx.x + dy.y + dz.z;
                    s.centered_div2 += cdiv * cdiv;
                }
        });
        SliceSums total;
        for (const SliceSums& s : part) {
            total.speed += s.speed;
            total.kinetic += s.kinetic;
            total.fluctuation += s.fluctuation;
            total.gradient2 += s.gradient2;
            total.centered_div2 += s.centered_div2;
            total.mac_div2 += s.mac_div2;
            total.smoke += s.smoke;
            total.max_speed = std::max(total.max_speed, s.max_speed);
            total.max_temperature = std::max(total.max_temperature, s.max_temperature);
        }
        const double cells = double(grid.voxel_count());
        const double interior = double(n.x - 2) * double(n.y - 2) * double(n.z - 2);
        stats.mean_speed = total.speed / cells;
        stats.max_speed = total.max_speed;
        stats.kinetic_energy = total.kinetic / cells;
        stats.fluctuation_energy = total.fluctuation / cells;
        stats.gradient_rms = std::sqrt(total.gradient2 / interior);
        if (stats.gradient_rms > 0.0) {
            stats.divergence_rel = std::sqrt(total.mac_div2 / cells) / stats.gradient_rms;
            stats.centered_divergence_rel = std::sqrt(total.centered_div2 / interior) / stats.gradient_rms;
        }
        stats.smoke = total.smoke;
        stats.max_temperature = total.max_temperature;
        stats.top_outflow = boundary_flux().top_net;
    }

    BoundaryFlux boundary_flux() const {
        BoundaryFlux flux;
        const auto closed = [&](float v) { flux.closed_max = std::max(flux.closed_max, double(std::abs(v))); };
        for (int k = 0; k < n.z; ++k) {
            for (int j = 0; j < n.y; ++j) {
                closed(velocity.u(0, j, k));
                closed(velocity.u(n.x, j, k));
            }
            for (int i = 0; i < n.x; ++i) {
                closed(velocity.v(i, 0, k));
                closed(velocity.v(i, n.y, k));
            }
        }
        const double area = h * h;
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                closed(velocity.w(i, j, 0));
                const double top = double(velocity.w(i, j, n.z)) * area;
                flux.top_net += top;
                flux.top_abs += std::abs(top);
            }
        return flux;
    }

    std::vector<float> without_ghost(const Field3& f) const {
        return std::vector<float>(f.v.begin(), f.v.begin() + std::ptrdiff_t(grid.voxel_count()));
    }
};

Solver::Solver(const PlumeParams& params) : impl_(std::make_unique<Impl>(params)) {}
Solver::~Solver() = default;
FrameStats Solver::advance_frame() { return impl_->advance_frame(); }
Frame Solver::velocity() const { return impl_->current; }
std::vector<float> Solver::temperature() const { return impl_->without_ghost(impl_->temperature); }
std::vector<float> Solver::density() const { return impl_->without_ghost(impl_->density); }
BoundaryFlux Solver::boundary_flux() const { return impl_->boundary_flux(); }
const Grid& Solver::grid() const { return impl_->grid; }
int Solver::frames_done() const { return impl_->frames_done; }

}  // namespace plume
}  // namespace loopfield
