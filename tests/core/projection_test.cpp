// The pressure solver and the divergence-free projection: the operator on a hand-solved case, the
// residual it reports against an independent stencil, fields that are already divergence-free,
// fields that are not, thread-count independence, and the refusals.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <glm/vector_relational.hpp>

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

double rms_difference(const Frame& a, const Frame& b) {
    double s = 0;
    for (std::size_t c = 0; c < a.size(); ++c) {
        const glm::dvec3 d = glm::dvec3(a[c]) - glm::dvec3(b[c]);
        s += d.x * d.x + d.y * d.y + d.z * d.z;
    }
    return std::sqrt(s / double(a.size()));
}

/// RMS over interior voxels of the central-difference divergence (DESIGN.md's measure inside).
double central_divergence(const Grid& g, const Frame& f) {
    double s = 0, count = 0;
    const double inv_2h = 0.5 / g.voxel_size;
    for (int k = 1; k < g.dims.z - 1; ++k)
        for (int j = 1; j < g.dims.y - 1; ++j)
            for (int i = 1; i < g.dims.x - 1; ++i) {
                const double div = (double(f[g.index(i + 1, j, k)].x) - f[g.index(i - 1, j, k)].x +
                                    double(f[g.index(i, j + 1, k)].y) - f[g.index(i, j - 1, k)].y +
                                    double(f[g.index(i, j, k + 1)].z) - f[g.index(i, j, k - 1)].z) *
                                   inv_2h;
                s += div * div;
                ++count;
            }
    return std::sqrt(s / count);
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

// u = (f(y, z), g(x, z), h(x, y)): each face average along its own axis is the same value, so the
// MAC divergence is exactly zero and the projection returns the frame bit for bit.
TEST(Projection, SeparableFieldIsReturnedExactly) {
    const Grid g = make_grid({20, 16, 12});
    Frame f(g.voxel_count());
    for (int k = 0; k < g.dims.z; ++k)
        for (int j = 0; j < g.dims.y; ++j)
            for (int i = 0; i < g.dims.x; ++i)
                f[g.index(i, j, k)] = glm::vec3(std::sin(0.3f * j + 0.2f * k), std::cos(0.5f * i - 0.1f * k),
                                                std::sin(0.7f * i) * std::cos(0.4f * j));
    const Frame before = f;
    const ProjectionResult r = project_divergence_free(g, f);
    EXPECT_EQ(r.mac_divergence_before, 0.0);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(identical(f, before));
}

// The central-difference curl of a smooth vector potential that vanishes near the border: inside,
// averaging to faces turns the MAC divergence into the central one, and div curl = 0 exactly for
// central differences, so the field is divergence-free up to float rounding. The projection may
// change it only at that level.
TEST(Projection, CurlOfAPotentialIsLeftAlone) {
    const Grid g = make_grid({28, 24, 20}, 0.05);
    const glm::ivec3 n = g.dims;
    std::vector<glm::dvec3> a(g.voxel_count(), glm::dvec3(0.0));
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                // A bump in each component, zero within 3 voxels of every face.
                const glm::dvec3 s((i - 3.0) / (n.x - 7.0), (j - 3.0) / (n.y - 7.0), (k - 3.0) / (n.z - 7.0));
                if (glm::any(glm::lessThan(s, glm::dvec3(0.0))) || glm::any(glm::greaterThan(s, glm::dvec3(1.0))))
                    continue;
                const double bump = std::pow(std::sin(M_PI * s.x) * std::sin(M_PI * s.y) * std::sin(M_PI * s.z), 2);
                a[g.index(i, j, k)] = bump * glm::dvec3(std::cos(5 * s.y), std::sin(4 * s.z + s.x), s.x * s.y);
            }
    Frame f(g.voxel_count(), glm::vec3(0.0f));
    const double inv_2h = 0.5 / g.voxel_size;
    for (int k = 1; k < n.z - 1; ++k)
        for (int j = 1; j < n.y - 1; ++j)
            for (int i = 1; i < n.x - 1; ++i) {
                const glm::dvec3 dx = (a[g.index(i + 1, j, k)] - a[g.index(i - 1, j, k)]) * inv_2h;
                const glm::dvec3 dy = (a[g.index(i, j + 1, k)] - a[g.index(i, j - 1, k)]) * inv_2h;
                const glm::dvec3 dz = (a[g.index(i, j, k + 1)] - a[g.index(i, j, k - 1)]) * inv_2h;
                f[g.index(i, j, k)] = glm::vec3(dy.z - dz.y, dz.x - dx.z, dx.y - dy.x);
            }
    ASSERT_GT(rms(f), 1.0);
    const Frame before = f;
    const ProjectionResult r = project_divergence_free(g, f);
    // Float rounding of velocities of order 10 gives MAC divergence of order 1e-6 / h.
    EXPECT_LT(r.mac_divergence_before, 1e-5 * rms(before) / g.voxel_size);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(rms_difference(f, before), 1e-6 * rms(before));
}

TEST(Projection, DivergentFieldsReachTheTolerance) {
    struct Case {
        Grid grid;
        Frame frame;
        PressureBoundaries boundaries;
    };
    const Grid odd = make_grid({17, 13, 11}), large = make_grid({40, 36, 48}, 0.05);
    std::vector<Case> cases = {{odd, random_frame(odd, 1), PressureBoundaries{}},
                               {odd, random_frame(odd, 2), plume_boundaries()},
                               {large, random_frame(large, 3), PressureBoundaries{}},
                               {large, smooth_divergent_frame(large), PressureBoundaries{}}};
    for (Case& c : cases) {
        SCOPED_TRACE(describe(c.grid) + ", " + describe(c.boundaries));
        ProjectionOptions o;
        o.boundaries = c.boundaries;
        o.threads = 2;
        const double central_before = central_divergence(c.grid, c.frame);
        const ProjectionResult r = project_divergence_free(c.grid, c.frame, o);
        EXPECT_TRUE(r.converged);
        EXPECT_GT(r.iterations, 0);
        EXPECT_LE(r.relative_residual, o.tolerance);
        EXPECT_GT(r.mac_divergence_before, 1.0);
        // The corrected faces' divergence is the residual (in double, so up to rounding only).
        EXPECT_NEAR(r.mac_divergence_after, r.relative_residual * r.mac_divergence_before,
                    1e-6 * r.mac_divergence_after + 1e-12 * r.mac_divergence_before);
        EXPECT_LE(r.mac_divergence_after, 1.0001 * o.tolerance * r.mac_divergence_before);
        // The central-difference divergence of the cell-centred result is reduced but not zero
        // (measured: to 0.68 of its value on voxel noise).
        const double central_after = central_divergence(c.grid, c.frame);
        EXPECT_LT(central_after, 0.8 * central_before);
        EXPECT_GT(central_after, 1e3 * r.mac_divergence_after);
        EXPECT_NO_THROW(validate_frame(c.grid, c.frame, "projected"));
    }
    // On the smooth field the central divergence falls to a few percent (measured 2.9 %).
    Frame smooth = smooth_divergent_frame(large);
    const double before = central_divergence(large, smooth);
    project_divergence_free(large, smooth);
    EXPECT_LT(central_divergence(large, smooth), 0.05 * before);
}

// With walls all round but the top (the plume's faces), the face corrections can be rebuilt from
// the change of the output: each cell's change on an axis is minus the mean of its two faces'
// corrections, and a wall is not corrected, so starting from the -x wall the next face's correction
// is 2 (u - u') - the previous one; the same along y, and along z from the floor. The rebuilt
// corrections must vanish at the +x and +y walls too, and the faces of step 1 minus them must have
// (almost) no divergence.
TEST(Projection, WallsAreNotCorrectedAndTheCorrectedFacesHaveNoDivergence) {
    const Grid g = make_grid({14, 11, 9});
    const glm::ivec3 n = g.dims;
    const Frame input = random_frame(g, 21);
    Frame f = input;
    ProjectionOptions o;
    o.boundaries = plume_boundaries();
    o.tolerance = 1e-10;
    const ProjectionResult r = project_divergence_free(g, f, o);
    ASSERT_TRUE(r.converged);
    std::vector<double> u(std::size_t(n.x + 1) * n.y * n.z), v(std::size_t(n.x) * (n.y + 1) * n.z),
        w(std::size_t(n.x) * n.y * (n.z + 1));
    const auto iu = [&](int i, int j, int k) { return std::size_t(i + (n.x + 1) * (j + n.y * k)); };
    const auto iv = [&](int i, int j, int k) { return std::size_t(i + n.x * (j + (n.y + 1) * k)); };
    const auto iw = [&](int i, int j, int k) { return std::size_t(i + n.x * (j + n.y * k)); };
    const auto in = [&](int i, int j, int k) { return glm::dvec3(input[g.index(i, j, k)]); };
    // Corrections, rebuilt face by face.
    std::vector<double> gu(u.size(), 0.0), gv(v.size(), 0.0), gw(w.size(), 0.0);
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const glm::dvec3 change = in(i, j, k) - glm::dvec3(f[g.index(i, j, k)]);
                gu[iu(i + 1, j, k)] = 2.0 * change.x - gu[iu(i, j, k)];
                gv[iv(i, j + 1, k)] = 2.0 * change.y - gv[iv(i, j, k)];
                gw[iw(i, j, k + 1)] = 2.0 * change.z - gw[iw(i, j, k)];
            }
    // Step 1's faces (walls carry 0, the open top its border cell's value), minus the corrections.
    for (int k = 0; k < n.z; ++k)
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                if (i > 0) u[iu(i, j, k)] = 0.5 * (in(i - 1, j, k).x + in(i, j, k).x) - gu[iu(i, j, k)];
                if (j > 0) v[iv(i, j, k)] = 0.5 * (in(i, j - 1, k).y + in(i, j, k).y) - gv[iv(i, j, k)];
                if (k > 0) w[iw(i, j, k)] = 0.5 * (in(i, j, k - 1).z + in(i, j, k).z) - gw[iw(i, j, k)];
                if (k == n.z - 1) w[iw(i, j, n.z)] = in(i, j, k).z - gw[iw(i, j, n.z)];
            }
    double wall = 0, div2 = 0, top = 0;
    for (int k = 0; k < n.z; ++k) {
        for (int j = 0; j < n.y; ++j) wall = std::max(wall, std::abs(gu[iu(n.x, j, k)]));
        for (int i = 0; i < n.x; ++i) wall = std::max(wall, std::abs(gv[iv(i, n.y, k)]));
        for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i) {
                const double div = (u[iu(i + 1, j, k)] - u[iu(i, j, k)] + v[iv(i, j + 1, k)] - v[iv(i, j, k)] +
                                    w[iw(i, j, k + 1)] - w[iw(i, j, k)]) /
                                   g.voxel_size;
                div2 += div * div;
            }
    }
    for (int j = 0; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) top += std::abs(gw[iw(i, j, n.z)]);
    // Float rounding of the output (about 1e-7 of velocities of order 1), carried along a row.
    EXPECT_LT(wall, 1e-5);
    EXPECT_LT(std::sqrt(div2 / double(g.voxel_count())), 1e-5 * r.mac_divergence_before);
    EXPECT_GT(top, 0.1);  // the open top is corrected
}

TEST(Projection, UniformFlowThroughOpenFacesIsUnchanged) {
    const Grid g = make_grid({12, 6, 6});
    Frame f(g.voxel_count(), glm::vec3(1.0f, -2.0f, 0.5f));
    const Frame uniform = f;
    const ProjectionResult r = project_divergence_free(g, f);
    EXPECT_EQ(r.iterations, 0);
    EXPECT_EQ(r.mac_divergence_before, 0.0);
    EXPECT_TRUE(identical(f, uniform));
}

TEST(Projection, BitIdenticalForAnyThreadCount) {
    const Grid g = make_grid({32, 24, 20});  // large enough for the slice loops to run in parallel
    const Frame input = random_frame(g, 11);
    ProjectionOptions o;
    o.boundaries[Face::z_min] = Boundary::neumann;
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
        EXPECT_EQ(results[0].mac_divergence_before, results[t].mac_divergence_before);
        EXPECT_EQ(results[0].mac_divergence_after, results[t].mac_divergence_after);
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
                          bad.boundaries = PressureBoundaries::all(Boundary::neumann);
                          return bad;
                      }()),
                      "no open (Dirichlet) face");
}

TEST(Projection, ReportsWhenTheIterationLimitStopsIt) {
    const Grid g = make_grid({24, 20, 16});
    Frame f = random_frame(g, 5);
    ProjectionOptions o;
    o.max_iterations = 1;
    o.tolerance = 1e-12;
    const ProjectionResult r = project_divergence_free(g, f, o);
    EXPECT_EQ(r.iterations, 1);
    EXPECT_FALSE(r.converged);
    EXPECT_GT(r.relative_residual, o.tolerance);
    EXPECT_LT(r.mac_divergence_after, r.mac_divergence_before);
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
    o.boundaries = PressureBoundaries::all(Boundary::neumann);
    EXPECT_ERROR_WITH(project_divergence_free(g, f, o), "no open (Dirichlet) face");
    Grid bad_grid = g;
    bad_grid.voxel_size = -1.0;
    EXPECT_THROW(project_divergence_free(bad_grid, f), Error);
    EXPECT_TRUE(identical(f, original));
}
