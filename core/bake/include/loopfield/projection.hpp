// loopfield — the pressure Poisson solver of MAC-grid simulations (multigrid-preconditioned
// conjugate gradients), and the projection that makes a cell-centred velocity frame free of the
// divergence the loop measures see.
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

/// What a projection does at one face of the grid.
enum class FaceFlow {
    keep,    // the flux through the face, the sum of its voxels' normal velocity, is kept; the
             // correction may spread it differently over the face
    open,    // the correction may change the flux through the face
    closed,  // a wall: the border voxels' normal velocity is set to 0, and kept
};
/// "keep", "open", "closed".
const char* to_string(FaceFlow flow);
/// The inverse of to_string; throws Error naming the text and the choices.
FaceFlow face_flow_from_string(const std::string& text);

/// The condition of each of the six faces, indexed by Face (-x, +x, -y, +y, -z, +z).
struct FaceFlows {
    std::array<FaceFlow, 6> faces{FaceFlow::keep, FaceFlow::keep, FaceFlow::keep,
                                  FaceFlow::keep, FaceFlow::keep, FaceFlow::keep};

    static FaceFlows all(FaceFlow flow) {
        FaceFlows f;
        f.faces.fill(flow);
        return f;
    }
    FaceFlow& operator[](Face face) { return faces[std::size_t(face)]; }
    FaceFlow operator[](Face face) const { return faces[std::size_t(face)]; }
    bool operator==(const FaceFlows& o) const { return faces == o.faces; }
    bool operator!=(const FaceFlows& o) const { return faces != o.faces; }
};

/// "keep" when all six agree, else "-x keep, +x open, ..." — for messages and provenance.
std::string describe(const FaceFlows& flows);
/// The inverse of describe, and six words in Face order ("closed,closed,closed,closed,closed,open");
/// throws Error naming what it cannot read.
FaceFlows face_flows_from_string(const std::string& text);

struct ProjectionOptions {
    double tolerance = 1e-3;   // the divergence left, over the divergence before; in (0, 1)
    int max_iterations = 400;  // the solve gives up here; the result says how far it got
    int threads = 0;           // 0: all hardware threads; results are bit-identical for any count
    // Every face keeps its flux by default: a loop's frames are blends of the input's, and what
    // crossed the input's faces (a wall's nothing, an inflow's wind) should cross the loop's.
    FaceFlows faces;
};

struct ProjectionResult {
    int iterations = 0;              // conjugate-gradient iterations
    double relative_residual = 0.0;  // divergence_after / divergence_before (0 when there was none)
    bool converged = true;           // relative_residual <= tolerance
    double divergence_before = 0.0;  // RMS over voxels of the central-difference divergence, 1/s
    double divergence_after = 0.0;   // the same after the correction (before rounding to float)
};

/// Makes a cell-centred frame free of the divergence DESIGN.md measures: the central-difference
/// divergence D v, one-sided at the grid's faces, that `loopfield metrics` reports. The correction
/// is the smallest (in the sum of squares over voxels) that removes it, v - P D^T lambda with
/// D P D^T lambda = D v, where P takes from the correction's normal component on each kept face its
/// mean over the face (so the face's flux stays) and zeroes it on each closed face (whose voxels'
/// normal velocity is set to 0 first). lambda is found by conjugate gradients, preconditioned with a
/// multigrid V-cycle on each parity class of cells; it keeps the lowest divergence it reaches, and
/// stops when that no longer falls (float rounding) or at max_iterations. Because the operator is the measure's own, the
/// divergence left is `tolerance` of what it was everywhere, the voxels at the faces included; a
/// pressure projection on a staggered grid lowers the central divergence only to a fraction and
/// moves it to the faces. A frame with no divergence is returned unchanged.
///
/// Per frame and linear (up to the solve's tolerance), with no state carried between calls, so
/// applying it to each frame of a periodic loop keeps the loop periodic. Deterministic: every sum is
/// taken per z-slice, then in slice order, so results are bit-identical for any thread count.
/// Validates the grid, the options (tolerance finite in (0, 1), max_iterations >= 1, threads >= 0,
/// each face keep, open or closed) and the frame (one vector per voxel, all finite), throwing Error
/// naming the problem; the frame is unchanged when it throws.
ProjectionResult project_divergence_free(const Grid& grid, Frame& frame, const ProjectionOptions& options = {});

/// project_divergence_free for many frames on one grid: keeps its threads and its buffers (about 120
/// bytes per voxel) between frames, where the one-shot call allocates them each time. Every frame
/// starts from no correction, so each result depends on its own frame only (bit-identical to the
/// one-shot call). Not thread-safe: one frame at a time per projector.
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
