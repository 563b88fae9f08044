// loopfield — pressure projection: the Poisson solver (multigrid-preconditioned conjugate gradients)
// and a divergence-free projection of a cell-centred velocity frame.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield {

/// A face of the box domain.
enum class Face { x_min, x_max, y_min, y_max, z_min, z_max };
/// "-x", "+x", "-y", "+y", "-z", "+z".
const char* to_string(Face face);

/// The pressure's condition on one domain face.
enum class Boundary {
    neumann,    // a wall: no flux through the face, so the cells at it have no neighbour there
    dirichlet,  // open: pressure 0 in a ghost layer of cells outside the face
};

/// The condition of each of the six faces, indexed by Face (-x, +x, -y, +y, -z, +z). The default
/// opens every face. At least one face must be Dirichlet: with walls all round the operator is
/// singular (constant pressure is in its null space) and the solvers refuse it.
struct PressureBoundaries {
    std::array<Boundary, 6> faces{Boundary::dirichlet, Boundary::dirichlet, Boundary::dirichlet,
                                  Boundary::dirichlet, Boundary::dirichlet, Boundary::dirichlet};

    static PressureBoundaries all(Boundary boundary) {
        PressureBoundaries b;
        b.faces.fill(boundary);
        return b;
    }
    Boundary& operator[](Face face) { return faces[std::size_t(face)]; }
    Boundary operator[](Face face) const { return faces[std::size_t(face)]; }
    bool any_dirichlet() const {
        for (Boundary b : faces)
            if (b == Boundary::dirichlet) return true;
        return false;
    }
    bool operator==(const PressureBoundaries& o) const { return faces == o.faces; }
    bool operator!=(const PressureBoundaries& o) const { return faces != o.faces; }
};

/// "-x wall, +x wall, -y wall, +y wall, -z wall, +z open" — for messages.
std::string describe(const PressureBoundaries& boundaries);

/// Solves A phi = b on an nx x ny x nz cell grid, A = -h^2 Laplacian with the 7-point stencil:
/// (A phi)_c = sum over c's six faces of (phi_c - phi_neighbour), where a Dirichlet face's
/// neighbour is the ghost value 0 and a Neumann face contributes nothing. A is symmetric positive
/// definite (given one Dirichlet face). Conjugate gradients preconditioned with one geometric
/// multigrid V-cycle (red-black Gauss-Seidel, symmetric; 2 x 2 x 2 coarsening with sum restriction
/// and constant prolongation; the operator re-discretised on each level).
///
/// On a MAC grid with b = -(net outflow of each cell, in velocity units), subtracting
/// phi_hi - phi_lo from each face velocity (0 for the ghost beyond a Dirichlet face; Neumann faces
/// are left alone) leaves each cell the net outflow -(b - A phi): zero to the solve's residual.
///
/// Deterministic: every reduction is summed per z-slice, then in slice order, and each update is
/// independent per cell, so results are bit-identical for any thread count. Uses its own threads
/// (std::thread); not thread-safe: one solve at a time per solver.
class PressureSolver {
public:
    /// Throws Error naming the problem: a side below 1, a negative thread count, or no Dirichlet face.
    /// threads = 0: all hardware threads.
    PressureSolver(glm::ivec3 cells, const PressureBoundaries& boundaries, int threads = 0);
    ~PressureSolver();
    PressureSolver(PressureSolver&&) noexcept;
    PressureSolver& operator=(PressureSolver&&) noexcept;

    struct Result {
        int iterations = 0;
        double relative_residual = 0.0;  ///< ||b - A phi||2 / ||b||2 (0 when b = 0)
    };

    /// phi holds the initial guess (dropped for zero when its residual exceeds ||b||) and receives
    /// the solution; both vectors have one value per cell, x fastest. Stops when the relative
    /// residual is at most `tolerance` or after `max_iterations` (the residual reached is returned).
    /// Throws Error on a size mismatch, a tolerance that is not finite and > 0, or max_iterations < 1.
    Result solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance, int max_iterations);

    glm::ivec3 cells() const;
    const PressureBoundaries& boundaries() const;
    int multigrid_levels() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

struct ProjectionOptions {
    double tolerance = 1e-6;   // relative residual of the pressure solve, in (0, 1)
    int max_iterations = 200;  // PCG gives up here; the result says how far it got
    int threads = 0;           // 0: all hardware threads; results are bit-identical for any count
    // All faces open by default: a loop's domain is a window into a larger flow, so fluid may cross
    // any face. A Neumann face is a wall: the flux through it is set to zero.
    PressureBoundaries boundaries;
};

struct ProjectionResult {
    int iterations = 0;                // PCG iterations
    double relative_residual = 0.0;    // ||b - A phi||2 / ||b||2 (0 when the field had no MAC divergence)
    bool converged = true;             // relative_residual <= tolerance
    double mac_divergence_before = 0;  // RMS over cells of the MAC face divergence, 1/s (velocity / length)
    double mac_divergence_after = 0;   // the same after the correction: relative_residual x the above
};

/// Makes a cell-centred frame divergence-free in the MAC sense, by a pressure projection:
///   1. velocities are averaged to the MAC faces: an interior face takes the mean of its two cells'
///      normal components; a boundary face takes its border cell's (on an open face), or 0 (a wall);
///   2. each cell's divergence is (sum of outward face velocities) / h;
///   3. the Poisson system of PressureSolver is solved for phi with that as right-hand side;
///   4. each face's velocity loses the pressure difference across it (phi_hi - phi_lo, with 0 in
///      the ghost layer beyond an open face; walls are not corrected);
///   5. each cell's velocity loses the mean of its two faces' corrections on each axis.
/// Step 5 averages the faces' corrections back to the cells rather than the corrected faces
/// themselves: averaging cells to faces and back is a (1/4, 1/2, 1/4) filter of each component
/// along its own axis, which would blur a field that is already divergence-free (and remove its
/// voxel-scale detail entirely). So a frame with no MAC divergence is returned unchanged, and the
/// change made is only the pressure gradient.
///
/// What is zeroed, to the solve's tolerance, is the MAC face divergence of the corrected faces of
/// step 4: mac_divergence_after = relative_residual x mac_divergence_before. The cell-centred frame
/// written back is not itself MAC-divergence-free when averaged to faces again, and the
/// central-difference divergence that DESIGN.md's "divergence" measure uses (metrics) is then small
/// but not zero: inside the grid it equals the MAC divergence of the re-averaged faces, which differs
/// from the zeroed one by the part of the correction that the averaging smooths away (mostly
/// voxel-scale content). Projecting again therefore changes the frame again: much less on a smooth
/// field, nearly as much on voxel-scale noise.
///
/// Per frame and linear (up to the solve's tolerance), with no state carried between calls, so
/// applying it to each frame of a periodic loop keeps the loop periodic.
/// Validates the grid, the options (tolerance finite in (0, 1), max_iterations >= 1, threads >= 0,
/// at least one open face) and the frame (one vector per voxel, all finite), throwing Error naming
/// the problem; the frame is unchanged when it throws.
ProjectionResult project_divergence_free(const Grid& grid, Frame& frame, const ProjectionOptions& options = {});

/// project_divergence_free for many frames on one grid: keeps its threads and its buffers (about
/// 100 bytes per voxel) between frames, where the one-shot call allocates them each time. Every
/// frame starts from zero pressure, so each result depends on its own frame only (bit-identical to
/// the one-shot call). Not thread-safe: one frame at a time per projector.
class DivergenceProjector {
public:
    /// Validates the grid and the options as project_divergence_free does.
    explicit DivergenceProjector(const Grid& grid, const ProjectionOptions& options = {});
    ~DivergenceProjector();
    DivergenceProjector(DivergenceProjector&&) noexcept;
    DivergenceProjector& operator=(DivergenceProjector&&) noexcept;

    /// Validates the frame against the grid (size, finite values), then projects it in place.
    ProjectionResult project(Frame& frame);

    const Grid& grid() const;
    const ProjectionOptions& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace loopfield
