// The pressure solver and the divergence-free projection: the solver's operator on a hand-solved
// case and its residual against an independent stencil; the projection's divergence against an
// independent central-difference stencil on every face condition, what it keeps at the faces,
// fields it leaves alone, the smallest correction, thread-count independence, and the refusals.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "loopfield/projection.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

Grid make_grid(glm::ivec3 dims, double h = 0.1) {
    Grid g;
    g.dims = dims;
    g.origin = {-1.0, 0.5, 2.0};
    g.voxel_size = h;
    return g;
}

Frame random_frame(const Grid& g, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Frame f(g.voxel_count());
    for (glm::vec3& v : f) v = {u(rng), u(rng), u(rng)};
    return f;
}

/// A smooth field with divergence, in world units.
Frame smooth_divergent_frame(const Grid& g) {
    Frame f(g.voxel_count());
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const glm::dvec3 p = g.voxel_center(i, j, k);
                f[g.index(i, j, k)] = glm::vec3(std::sin(3 * p.x) * std::cos(2 * p.y) + p.z, std::cos(p.x + 2 * p.z),
                                                std::sin(4 * p.y) * p.x + std::cos(3 * p.z));
            }
    return f;
}

bool identical(const Frame& a, const Frame& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

double rms(const Frame& f) {
    double s = 0;
    for (const glm::vec3& v : f) s += double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z;
    return std::sqrt(s / double(f.size()));
}

/// The divergence DESIGN.md measures at each voxel, written out independently of the library:
/// central differences inside, one-sided at the faces.
std::vector<double> measured_divergence(const Grid& g, const Frame& f) {
    std::vector<double> div(g.voxel_count(), 0.0);
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const glm::ivec3 p(i, j, k);
                for (int axis = 0; axis < 3; ++axis) {
                    glm::ivec3 lo = p, hi = p;
                    lo[axis] = std::max(0, p[axis] - 1);
                    hi[axis] = std::min(g.dims[axis] - 1, p[axis] + 1);
                    if (lo == hi) continue;
                    div[g.index(i, j, k)] += (double(f[g.index(hi.x, hi.y, hi.z)][axis]) - f[g.index(lo.x, lo.y, lo.z)][axis]) /
                                             (double(hi[axis] - lo[axis]) * g.voxel_size);
                }
            }
    return div;
}

/// RMS of that divergence over the voxels on the grid's faces (faces = true) or off them.
double divergence_rms(const Grid& g, const Frame& f, bool faces) {
    const std::vector<double> div = measured_divergence(g, f);
    double s = 0, count = 0;
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const bool on_face = i == 0 || j == 0 || k == 0 || i == g.dims.x - 1 || j == g.dims.y - 1 || k == g.dims.z - 1;
                if (on_face != faces) continue;
                s += div[g.index(i, j, k)] * div[g.index(i, j, k)];
                ++count;
            }
    return std::sqrt(s / count);
}

double divergence_rms(const Grid& g, const Frame& f) {
    const std::vector<double> div = measured_divergence(g, f);
    return std::sqrt(std::inner_product(div.begin(), div.end(), div.begin(), 0.0) / double(div.size()));
}

/// A x for the documented operator, written out independently of the library's stencil.
std::vector<double> apply_operator(glm::ivec3 n, const PressureBoundaries& b, const std::vector<double>& x) {
    std::vector<double> y(x.size());
    const auto at = [&](int i, int j, int k) { return x[std::size_t(i + n.x * (j + n.y * k))]; };
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const double c = at(i, j, k);
                double sum = 0;
                const glm::ivec3 p(i, j, k);
                for (int axis = 0; axis < 3; ++axis)
                    for (int side = 0; side < 2; ++side) {
                        glm::ivec3 q = p;
                        q[axis] += side ? 1 : -1;
                        if (q[axis] >= 0 && q[axis] < n[axis]) sum += c - at(q.x, q.y, q.z);
                        else if (b.faces[std::size_t(2 * axis + side)] == Boundary::dirichlet) sum += c;  // ghost 0
                    }
                y[std::size_t(i + n.x * (j + n.y * k))] = sum;
            }
    return y;
}

double norm(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s);
}

PressureBoundaries plume_boundaries() {
    PressureBoundaries b = PressureBoundaries::all(Boundary::neumann);
    b[Face::z_max] = Boundary::dirichlet;
    return b;
}

}  // namespace

TEST(PressureBoundaries, DefaultOpensEveryFaceAndDescribesEach) {
    const PressureBoundaries b;
    for (Boundary f : b.faces) EXPECT_EQ(f, Boundary::dirichlet);
    EXPECT_TRUE(b.any_dirichlet());
    EXPECT_FALSE(PressureBoundaries::all(Boundary::neumann).any_dirichlet());
    EXPECT_EQ(describe(plume_boundaries()), "-x wall, +x wall, -y wall, +y wall, -z wall, +z open");
    EXPECT_STREQ(to_string(Face::y_min), "-y");
}

// Three cells in a row, walls all round but -x: A = [[2, -1, 0], [-1, 2, -1], [0, -1, 1]], and
// A (1, 1, 1) = (1, 0, 0).
TEST(PressureSolver, SolvesAHandComputedSystem) {
    PressureBoundaries b = PressureBoundaries::all(Boundary::neumann);
    b[Face::x_min] = Boundary::dirichlet;
    PressureSolver solver({3, 1, 1}, b, 1);
    std::vector<double> phi(3, 0.0);
    const auto r = solver.solve(phi, {1.0, 0.0, 0.0}, 1e-12, 50);
    EXPECT_LE(r.relative_residual, 1e-12);
    for (double p : phi) EXPECT_NEAR(p, 1.0, 1e-10);
}

// The reported residual is that of the documented operator, for each kind of face set, on grids
// with odd sides (partial coarse cells) and flat ones.
TEST(PressureSolver, ReachesToleranceOfTheDocumentedOperator) {
    PressureBoundaries only_minus_y = PressureBoundaries::all(Boundary::neumann);
    only_minus_y[Face::y_min] = Boundary::dirichlet;
    PressureBoundaries mixed;
    mixed[Face::x_max] = Boundary::neumann;
    mixed[Face::z_min] = Boundary::neumann;
    for (const glm::ivec3 n : {glm::ivec3(17, 13, 11), glm::ivec3(32, 24, 20), glm::ivec3(9, 1, 30)})
        for (const PressureBoundaries& b : {PressureBoundaries{}, plume_boundaries(), only_minus_y, mixed}) {
            const std::size_t count = std::size_t(n.x) * n.y * n.z;
            std::mt19937 rng(7);
            std::normal_distribution<double> g;
            std::vector<double> rhs(count), phi(count, 0.0);
            for (double& v : rhs) v = g(rng);
            PressureSolver solver(n, b, 2);
            const auto r = solver.solve(phi, rhs, 1e-8, 200);
            const std::vector<double> ax = apply_operator(n, b, phi);
            std::vector<double> residual(count);
            for (std::size_t c = 0; c < count; ++c) residual[c] = rhs[c] - ax[c];
            const double relative = norm(residual) / norm(rhs);
            SCOPED_TRACE(describe(b) + " on " + std::to_string(n.x) + "x" + std::to_string(n.y) + "x" +
                         std::to_string(n.z));
            EXPECT_LE(r.relative_residual, 1e-8);
            EXPECT_LT(r.iterations, 60);
            EXPECT_NEAR(relative, r.relative_residual, 1e-3 * r.relative_residual + 1e-14);
        }
}

TEST(PressureSolver, WarmStartFromTheSolutionNeedsNoIteration) {
    const glm::ivec3 n(16, 12, 10);
    PressureSolver solver(n, plume_boundaries(), 2);
    std::vector<double> rhs(std::size_t(n.x) * n.y * n.z), phi(rhs.size(), 0.0);
    for (std::size_t c = 0; c < rhs.size(); ++c) rhs[c] = std::sin(0.37 * double(c));
    solver.solve(phi, rhs, 1e-9, 200);
    const auto again = solver.solve(phi, rhs, 1e-6, 200);
    EXPECT_EQ(again.iterations, 0);
    EXPECT_LE(again.relative_residual, 1e-6);
    std::vector<double> zero_phi(rhs.size(), 1.0);
    const auto zero = solver.solve(zero_phi, std::vector<double>(rhs.size(), 0.0), 1e-6, 200);
    EXPECT_EQ(zero.iterations, 0);
    EXPECT_EQ(zero.relative_residual, 0.0);
    EXPECT_EQ(zero_phi, std::vector<double>(rhs.size(), 0.0));
}

TEST(PressureSolver, RefusesBadSetupsByName) {
    EXPECT_ERROR_WITH(PressureSolver({8, 8, 8}, PressureBoundaries::all(Boundary::neumann)), "no open (Dirichlet) face");
    EXPECT_ERROR_WITH(PressureSolver({8, 0, 8}, PressureBoundaries{}), "each side must be at least 1");
    EXPECT_ERROR_WITH(PressureSolver({8, 8, 8}, PressureBoundaries{}, -1), "thread count");
    PressureSolver solver({4, 4, 4}, PressureBoundaries{}, 1);
    std::vector<double> phi(64), b(63);
    EXPECT_ERROR_WITH(solver.solve(phi, b, 1e-6, 10), "b 63");
    b.resize(64);
    EXPECT_ERROR_WITH(solver.solve(phi, b, 0.0, 10), "tolerance");
    EXPECT_ERROR_WITH(solver.solve(phi, b, NAN, 10), "tolerance");
    EXPECT_ERROR_WITH(solver.solve(phi, b, 1e-6, 0), "max_iterations");
}


namespace {

/// The plume's faces: closed walls and floor, an open top.
FaceFlows plume_flows() {
    FaceFlows f = FaceFlows::all(FaceFlow::closed);
    f[Face::z_max] = FaceFlow::open;
    return f;
}

/// u = (f(y, z), g(x, z), h(x, y)): no component changes along its own axis, so every derivative
/// the divergence takes is exactly zero.
Frame separable_frame(const Grid& g) {
    Frame f(g.voxel_count());
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i)
                f[g.index(i, j, k)] = glm::vec3(std::sin(0.3f * j + 0.2f * k), std::cos(0.5f * i - 0.1f * k),
                                                std::sin(0.7f * i) * std::cos(0.4f * j));
    return f;
}

}  // namespace

/// A frame whose divergence a correction can remove whatever the faces keep: a separable frame (no
/// divergence, and any flux through the faces) plus noise with no normal velocity at a face that
/// is not open.
Frame removable_divergence(const Grid& g, const FaceFlows& faces, unsigned seed) {
    Frame f = random_frame(g, seed);
    const Frame base = separable_frame(g);
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i) {
                const glm::ivec3 at(i, j, k);
                glm::vec3& v = f[g.index(i, j, k)];
                for (int axis = 0; axis < 3; ++axis)
                    if ((at[axis] == 0 && faces.faces[std::size_t(2 * axis)] != FaceFlow::open) ||
                        (at[axis] == g.dims[axis] - 1 && faces.faces[std::size_t(2 * axis + 1)] != FaceFlow::open))
                        v[axis] = 0.0f;
                v += base[g.index(i, j, k)];
            }
    return f;
}

TEST(FaceFlows, DescribeAndReadBack) {
    EXPECT_EQ(describe(FaceFlows{}), "keep");
    EXPECT_EQ(describe(plume_flows()), "-x closed, +x closed, -y closed, +y closed, -z closed, +z open");
    EXPECT_EQ(face_flows_from_string("keep"), FaceFlows{});
    EXPECT_EQ(face_flows_from_string(describe(plume_flows())), plume_flows());
    EXPECT_EQ(face_flows_from_string("closed,closed,closed,closed,closed,open"), plume_flows());
    EXPECT_ERROR_WITH(face_flows_from_string("shut"), "face condition 'shut' is not keep, open or closed");
    EXPECT_ERROR_WITH(face_flows_from_string("open,open"), "give one for all faces or six");
    EXPECT_EQ(face_flows_from_string(" closed , closed,closed,closed, closed,open "), plume_flows());
    EXPECT_ERROR_WITH(face_flows_from_string("+x closed, -x closed, -y closed, +y closed, -z closed, +z open"),
                      "item 1 is not '-x keep|open|closed'");
    EXPECT_ERROR_WITH(face_flows_from_string("open,,open,open,open,open"), "item 2 is not '+x keep|open|closed'");
}

TEST(Projection, DivergenceFreeFramesAreReturnedExactly) {
    const Grid g = make_grid({20, 16, 12});
    for (const FaceFlows& faces : {FaceFlows{}, FaceFlows::all(FaceFlow::open)}) {
        Frame f = separable_frame(g);
        const Frame before = f;
        ProjectionOptions o;
        o.faces = faces;
        const ProjectionResult r = project_divergence_free(g, f, o);
        EXPECT_EQ(r.divergence_before, 0.0);
        EXPECT_EQ(r.iterations, 0);
        EXPECT_TRUE(r.converged);
        EXPECT_TRUE(identical(f, before)) << describe(faces);
    }
}

// On every face condition, random and smooth frames, odd and flat grids: the divergence the
// measures see, recomputed here from the float output, falls to the tolerance at the faces and off them.
TEST(Projection, RemovesTheMeasuredDivergenceAtTheFacesAndInside) {
    const Grid odd = make_grid({17, 13, 11}), large = make_grid({40, 36, 48}, 0.05), flat = make_grid({9, 1, 30});
    FaceFlows mixed = FaceFlows::all(FaceFlow::open);
    mixed[Face::x_max] = FaceFlow::keep;
    mixed[Face::z_min] = FaceFlow::closed;
    struct Case {
        Grid grid;
        Frame frame;
        FaceFlows faces;
    };
    const FaceFlows open = FaceFlows::all(FaceFlow::open);
    const std::vector<Case> cases = {{odd, random_frame(odd, 1), open},
                                     {odd, removable_divergence(odd, plume_flows(), 2), plume_flows()},
                                     {odd, removable_divergence(odd, mixed, 3), mixed},
                                     {odd, removable_divergence(odd, FaceFlows{}, 6), FaceFlows{}},
                                     {flat, random_frame(flat, 4), open},
                                     {large, smooth_divergent_frame(large), open},
                                     {large, removable_divergence(large, FaceFlows{}, 7), FaceFlows{}}};
    for (const Case& c : cases) {
        SCOPED_TRACE(describe(c.grid) + ", " + describe(c.faces));
        Frame f = c.frame;
        ProjectionOptions o;
        o.faces = c.faces;
        o.threads = 2;
        const double inside = divergence_rms(c.grid, f, false), faces = divergence_rms(c.grid, f, true);
        const ProjectionResult r = project_divergence_free(c.grid, f, o);
        EXPECT_TRUE(r.converged);
        EXPECT_GT(r.iterations, 0);
        EXPECT_LE(r.relative_residual, o.tolerance);
        EXPECT_NEAR(r.divergence_after, r.relative_residual * r.divergence_before, 1e-9 * r.divergence_before);
        // Float rounding of the output adds about 1e-7 of the velocities over h.
        const double rounding = 1e-6 * rms(c.frame) / c.grid.voxel_size;
        EXPECT_NEAR(divergence_rms(c.grid, f), r.divergence_after, rounding + 1e-6 * r.divergence_before);
        if (c.grid.dims.y > 2) EXPECT_LT(divergence_rms(c.grid, f, false), 2 * o.tolerance * inside + rounding);
        EXPECT_LT(divergence_rms(c.grid, f, true), 2 * o.tolerance * faces + rounding);
        EXPECT_NO_THROW(validate_frame(c.grid, f, "projected"));
    }
}

// Kept faces keep their flux (the sum of their voxels' normal velocity, up to float rounding) while
// its spread over the face changes; closed faces set each voxel's normal velocity to 0; open faces
// let the flux change; the tangential components at every face may change.
TEST(Projection, KeepsWhatEachFaceConditionSays) {
    const Grid g = make_grid({14, 11, 9});
    const glm::ivec3 n = g.dims;
    FaceFlows faces;
    faces[Face::x_max] = FaceFlow::open;
    faces[Face::y_min] = FaceFlow::closed;
    // No y flux through the y faces but what the closed one drops: the rest can be balanced.
    Frame input = removable_divergence(g, faces, 21);
    const Frame base = separable_frame(g);
    for (std::size_t v = 0; v < input.size(); ++v) input[v].y -= base[v].y;
    for (int k = 0; k < n.z; ++k)
        for (int i = 0; i < n.x; ++i) input[g.index(i, 0, k)].y = 1.0f;
    Frame f = input;
    ProjectionOptions o;
    o.faces = faces;
    ASSERT_TRUE(project_divergence_free(g, f, o).converged);
    // The flux through the -x, +x, +y, -z and +z faces before and after, and whether any voxel's changed.
    double before[6] = {}, after[6] = {};
    bool spread_changed = false, closed = true, tangential_changed = false;
    const auto add = [&](int face, std::size_t v, int axis) {
        before[face] += input[v][axis];
        after[face] += f[v][axis];
        spread_changed |= face == 0 && f[v][axis] != input[v][axis];
    };
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j) {
            add(0, g.index(0, j, k), 0);
            add(1, g.index(n.x - 1, j, k), 0);
            tangential_changed |= f[g.index(0, j, k)].y != input[g.index(0, j, k)].y;
        }
    for (int k = 0; k < n.z; ++k)
        for (int i = 0; i < n.x; ++i) {
            closed &= f[g.index(i, 0, k)].y == 0.0f;
            add(3, g.index(i, n.y - 1, k), 1);
        }
    for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) {
            add(4, g.index(i, j, 0), 2);
            add(5, g.index(i, j, n.z - 1), 2);
        }
    for (int face : {0, 3, 4, 5}) EXPECT_NEAR(after[face], before[face], 1e-5) << to_string(Face(face));
    EXPECT_GT(std::abs(after[1] - before[1]), 1e-3);  // the open +x face
    EXPECT_TRUE(spread_changed);
    EXPECT_TRUE(closed);
    EXPECT_TRUE(tangential_changed);
}

// The correction is the smallest that removes the divergence: it is orthogonal to every change
// that has none (here the separable fields, on open faces where every component is free).
TEST(Projection, TheCorrectionIsTheSmallest) {
    const Grid g = make_grid({16, 12, 10});
    const Frame input = random_frame(g, 5);
    Frame f = input;
    ProjectionOptions o;
    o.faces = FaceFlows::all(FaceFlow::open);
    o.tolerance = 1e-8;
    o.max_iterations = 2000;
    ASSERT_TRUE(project_divergence_free(g, f, o).converged);
    const Frame free_of_divergence = separable_frame(g);
    double dot = 0, correction = 0;
    for (std::size_t v = 0; v < f.size(); ++v) {
        const glm::dvec3 c = glm::dvec3(input[v]) - glm::dvec3(f[v]);
        dot += glm::dot(c, glm::dvec3(free_of_divergence[v]));
        correction += glm::dot(c, c);
    }
    ASSERT_GT(correction, 1.0);
    EXPECT_LT(std::abs(dot), 1e-5 * std::sqrt(correction) * rms(free_of_divergence) * std::sqrt(double(f.size())));
}

TEST(Projection, BitIdenticalForAnyThreadCount) {
    const Grid g = make_grid({32, 24, 20});  // large enough for the slice loops to run in parallel
    const Frame input = random_frame(g, 11);
    ProjectionOptions o;
    o.faces[Face::z_min] = FaceFlow::closed;
    std::vector<Frame> out;
    std::vector<ProjectionResult> results;
    for (int threads : {1, 2, 3, 2}) {
        o.threads = threads;
        Frame f = input;
        results.push_back(project_divergence_free(g, f, o));
        out.push_back(f);
    }
    for (std::size_t t = 1; t < out.size(); ++t) {
        EXPECT_TRUE(identical(out[0], out[t])) << t;
        EXPECT_EQ(results[0].iterations, results[t].iterations);
        EXPECT_EQ(results[0].relative_residual, results[t].relative_residual);
        EXPECT_EQ(results[0].divergence_before, results[t].divergence_before);
        EXPECT_EQ(results[0].divergence_after, results[t].divergence_after);
    }
    EXPECT_FALSE(identical(out[0], input));
}

// A projector reused over frames, in any order, gives each frame the one-shot call's result.
TEST(Projection, ProjectorMatchesTheOneShotCallFrameByFrame) {
    const Grid g = make_grid({24, 20, 16});
    ProjectionOptions o;
    o.threads = 2;
    std::vector<Frame> frames = {random_frame(g, 1), smooth_divergent_frame(g), random_frame(g, 2)};
    std::vector<Frame> expected = frames;
    std::vector<ProjectionResult> expected_results;
    for (Frame& f : expected) expected_results.push_back(project_divergence_free(g, f, o));
    DivergenceProjector projector(g, o);
    for (int f : {2, 0, 1, 0}) {
        Frame frame = frames[std::size_t(f)];
        const ProjectionResult r = projector.project(frame);
        EXPECT_TRUE(identical(frame, expected[std::size_t(f)])) << f;
        EXPECT_EQ(r.iterations, expected_results[std::size_t(f)].iterations);
        EXPECT_EQ(r.relative_residual, expected_results[std::size_t(f)].relative_residual);
    }
    Frame wrong(g.voxel_count() + 1);
    EXPECT_ERROR_WITH(projector.project(wrong), "has 7681 voxels, the grid has 7680");
    EXPECT_ERROR_WITH(DivergenceProjector(g, [] {
                          ProjectionOptions bad;
                          bad.faces[Face::y_max] = FaceFlow(7);
                          return bad;
                      }()),
                      "face +y has condition 7, not keep, open or closed");
}

TEST(Projection, ReportsWhenTheIterationLimitStopsIt) {
    const Grid g = make_grid({24, 20, 16});
    Frame f = random_frame(g, 5);
    ProjectionOptions o;
    o.max_iterations = 1;
    o.tolerance = 1e-9;
    const ProjectionResult r = project_divergence_free(g, f, o);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_FALSE(r.converged);
    EXPECT_GT(r.relative_residual, o.tolerance);
    EXPECT_LT(r.divergence_after, r.divergence_before);
}

TEST(Projection, RefusesBadInputsByNameAndLeavesTheFrame) {
    const Grid g = make_grid({6, 5, 4});
    Frame f = random_frame(g, 9);
    const Frame original = f;
    Frame short_frame(g.voxel_count() - 1);
    EXPECT_ERROR_WITH(project_divergence_free(g, short_frame), "has 119 voxels, the grid has 120");
    Frame bad = f;
    bad[g.index(2, 3, 1)].y = NAN;
    EXPECT_ERROR_WITH(project_divergence_free(g, bad), "voxel (2, 3, 1) has vy = nan");
    ProjectionOptions o;
    o.tolerance = 0.0;
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "tolerance is 0");
    o.tolerance = 1.0;
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "in (0, 1)");
    o.tolerance = INFINITY;
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "tolerance");
    o = {};
    o.max_iterations = 0;
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "max_iterations is 0");
    o = {};
    o.threads = -2;
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "thread count is -2");
    o = {};
    o.faces[Face::x_min] = FaceFlow(-1);
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "face -x has condition -1");
    Grid bad_grid = g;
    bad_grid.voxel_size = -1.0;
    EXPECT_THROW(project_divergence_free(bad_grid, f), Error);
    EXPECT_TRUE(identical(f, original));
}
