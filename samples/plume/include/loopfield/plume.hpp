// loopfield — a seeded incompressible smoke/fire plume simulator that makes the built-in demo input.
//
// Solver (what the numbers mean):
// - MAC (staggered) grid: vx on x-faces, vy on y-faces, vz on z-faces, temperature and smoke density at
//   voxel centres. Output velocities are averaged to voxel centres (DESIGN.md conventions), in world
//   units per second.
// - Boundaries: closed side walls and floor (zero normal velocity, free slip); open top (pressure 0 in a
//   ghost layer above the top voxels, so fluid leaves and ambient air with zero temperature and smoke
//   enters there).
// - Each substep: MacCormack advection with min/max clamping (or plain semi-Lagrangian) with RK2
//   back-traces through the velocity averaged to voxel centres; a smoke/heat source on a disc at the
//   floor whose temperature, upward injection velocity and horizontal jitter are modulated by seeded
//   space-time value noise (so the flow never repeats); cooling, smoke fading and linear drag; buoyancy
//   (buoyancy * T - smoke_weight * density, upward); vorticity confinement; pressure projection by
//   conjugate gradients preconditioned with one geometric multigrid V-cycle (MGPCG: red-black
//   Gauss-Seidel, 2 x 2 x 2 coarsening), stopping when ||r||2 <= pcg_tolerance * ||b||2 (r being the
//   cells' remaining net outflow), warm-started from the previous substep's pressure. The solver is
//   loopfield's own PressureSolver (loopfield/projection.hpp), with walls on the sides and floor and
//   the top open.
// - Deterministic: bit-identical for equal parameters, whatever the thread count (every reduction is
//   summed per z-slice, then in slice order; the noise is a counter-based hash of the seed).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield {
namespace plume {

enum class Advection { maccormack, semi_lagrangian };

struct PlumeParams {
    glm::ivec3 dims{50, 50, 100};  ///< voxels; x, y horizontal, z up; each at least 8
    double voxel_size = 0.02;      ///< world units (metres) per voxel: the default domain is 1 x 1 x 2 m
    int frames = 200;              ///< output frames
    double fps = 24.0;             ///< output frame rate; one frame is 1/fps seconds of simulated time
    std::uint64_t seed = 1;        ///< the source noise; equal seeds give bit-identical runs

    // Physics (world units, seconds; temperature and smoke density are dimensionless, ambient 0).
    double buoyancy = 4.0;            ///< upward acceleration per unit temperature, m/s^2
    double smoke_weight = 0.5;        ///< downward acceleration per unit smoke density, m/s^2
    double cooling = 0.8;             ///< temperature decays as exp(-cooling * t), 1/s
    double smoke_fade = 0.3;          ///< smoke density decays as exp(-smoke_fade * t), 1/s
    double vorticity = 0.35;          ///< vorticity confinement strength epsilon (force = eps * h * N x omega)
    double drag = 0.5;                ///< velocity relaxes as exp(-drag * t), 1/s: a crude eddy viscosity that
                                      ///< lets the box's large-scale circulation settle within a few seconds
    Advection advection = Advection::maccormack;

    // Source: a disc on the floor, centred horizontally.
    double source_radius = 0.12;      ///< disc radius, as a fraction of the domain's smaller horizontal width
    double source_height = 0.04;      ///< source layer thickness, as a fraction of the domain height (>= 1 voxel)
    double source_temperature = 1.0;  ///< temperature imposed in the source (before noise)
    double source_density = 1.0;      ///< smoke density imposed in the source
    double source_speed = 1.0;        ///< upward injection velocity in the source, m/s (before noise)
    double turbulence = 0.6;          ///< noise amplitude in [0, 1]: relative modulation of temperature and speed
    double noise_scale = 0.15;        ///< noise feature size, as a fraction of the domain width
    double noise_period = 0.3;        ///< noise correlation time, seconds

    // Time stepping and pressure solve.
    double max_cfl = 6.0;             ///< substeps per frame keep max speed * dt below this many voxels
    int max_substeps = 8;             ///< upper bound on substeps per frame
    double pcg_tolerance = 1e-5;      ///< relative residual ||r||2 / ||b||2 at which PCG stops
    int pcg_max_iterations = 200;     ///< PCG gives up here (the residual reached is reported)

    // Statistics.
    double fluctuation_window = 24.0; ///< frames: time constant of the running mean that fluctuations are measured about

    int threads = 0;                  ///< worker threads; 0 = all hardware threads. Results do not depend on it.
};

/// Throws loopfield::Error naming the first invalid field and its value.
void validate(const PlumeParams& params);

/// Statistics of one output frame (measured after its last substep).
struct FrameStats {
    int frame = 0;                  ///< 0-based output frame index
    double time = 0.0;              ///< simulated seconds at this frame
    int substeps = 0;               ///< substeps taken for this frame
    double mean_speed = 0.0;        ///< mean |u| over voxels, world units/s (voxel-centre velocities)
    double max_speed = 0.0;         ///< max |u| over voxels
    double kinetic_energy = 0.0;    ///< mean 0.5 |u|^2 over voxels
    double fluctuation_energy = 0.0;///< mean 0.5 |u - running mean|^2 over voxels; the running mean is
                                    ///< an exponential average over fluctuation_window frames
    double divergence_rel = 0.0;    ///< RMS of the solver's (MAC) divergence after projection / RMS of the velocity gradient
    double centered_divergence_rel = 0.0;  ///< the same for the output voxel-centre field with central
                                           ///< differences on interior voxels (what the loop metrics measure)
    double gradient_rms = 0.0;      ///< RMS over interior voxels of the Frobenius norm of the velocity gradient, 1/s
    int pcg_iterations = 0;         ///< most PCG iterations of any substep of this frame
    double pcg_residual = 0.0;      ///< largest final relative residual ||r||2/||b||2 of any substep
    double smoke = 0.0;             ///< total smoke, sum of density * voxel volume. Semi-Lagrangian and
                                    ///< MacCormack transport are not mass-conservative: on small grids it
                                    ///< runs up to 1.3 x the cumulative injection (less fading and outflow)
    double smoke_injected = 0.0;    ///< smoke added by the source during this frame
    double max_temperature = 0.0;   ///< hottest voxel
    double top_outflow = 0.0;       ///< volume leaving through the open top, world units^3/s (net)
};

struct PlumeResult {
    Sequence sequence;               ///< origin (0,0,0), the params' voxel size and fps; one frame per output frame
    std::vector<FrameStats> stats;   ///< one per frame
};

/// Simulates params.frames output frames. `progress`, when set, is called after each frame.
PlumeResult simulate(const PlumeParams& params,
                     const std::function<void(int done, int total, const FrameStats&)>& progress = {});

/// The first quasi-stationary frame: the smallest f such that for every frame g >= f the mean speed,
/// smoothed over a centred 9-frame window, is within 15 % of the mean over the last quarter of the run.
/// Throws Error when stats is empty.
int quasi_stationary_start(const std::vector<FrameStats>& stats);

/// The parameters (and the solver's version) as a JSON object, to record beside the output and to key caches.
std::string to_json(const PlumeParams& params);
/// Per-frame statistics as a JSON array of objects.
std::string to_json(const std::vector<FrameStats>& stats);

/// Flux through the domain's boundary faces in the current state, for checking boundary conditions.
struct BoundaryFlux {
    double closed_max = 0.0;  ///< largest |normal velocity| on any side-wall or floor face (0 by construction)
    double top_net = 0.0;     ///< net volume flux out through the top, world units^3/s
    double top_abs = 0.0;     ///< sum of |volume flux| through top faces
};

/// The solver itself, one output frame at a time (simulate() drives it). Use it directly to stream
/// frames to disk instead of holding the whole Sequence (12 bytes per voxel per frame: 600 MB for the
/// default 200 frames of 50 x 50 x 100). Not thread-safe; one solver per thread.
class Solver {
public:
    explicit Solver(const PlumeParams& params);  ///< validates params
    ~Solver();
    Solver(const Solver&) = delete;
    Solver& operator=(const Solver&) = delete;

    /// Advances one output frame (1/fps seconds) and returns its statistics.
    FrameStats advance_frame();
    /// The current velocity at voxel centres, world units/s.
    Frame velocity() const;
    /// Current temperature and smoke density at voxel centres, x fastest.
    std::vector<float> temperature() const;
    std::vector<float> density() const;
    BoundaryFlux boundary_flux() const;
    const Grid& grid() const;
    int frames_done() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace plume
}  // namespace loopfield
