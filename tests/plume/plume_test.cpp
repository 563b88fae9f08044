// The plume simulator: validation, projection quality, boundary conditions, source bookkeeping,
// determinism, the quasi-stationary rule and the JSON record. Small grids, so the suite takes seconds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loopfield/error.hpp"
#include "loopfield/plume.hpp"

namespace lp = loopfield::plume;

namespace {

lp::PlumeParams small_params(int frames = 24) {
    lp::PlumeParams p;
    p.dims = {16, 16, 32};
    p.frames = frames;
    p.threads = 2;
    return p;
}

bool frames_identical(const loopfield::Frame& a, const loopfield::Frame& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::vec3)) == 0;
}

/// RMS of the central-difference divergence and of the velocity gradient (Frobenius) over interior voxels.
struct CentredDerivatives {
    double divergence_rms = 0, gradient_rms = 0;
};
CentredDerivatives centred_derivatives(const loopfield::Grid& g, const loopfield::Frame& f) {
    double div2 = 0, grad2 = 0, count = 0;
    const double inv_2h = 0.5 / g.voxel_size;
    for (int k = 1; k < g.dims.z - 1; ++k)
        for (int j = 1; j < g.dims.y - 1; ++j)
            for (int i = 1; i < g.dims.x - 1; ++i) {
                const glm::dvec3 dx = glm::dvec3(f[g.index(i + 1, j, k)] - f[g.index(i - 1, j, k)]) * inv_2h;
                const glm::dvec3 dy = glm::dvec3(f[g.index(i, j + 1, k)] - f[g.index(i, j - 1, k)]) * inv_2h;
                const glm::dvec3 dz = glm::dvec3(f[g.index(i, j, k + 1)] - f[g.index(i, j, k - 1)]) * inv_2h;
                const double div = dx.x + dy.y + dz.z;
                div2 += div * div;
                grad2 += dx.x * dx.x + dx.y * dx.y + dx.z * dx.z + dy.x * dy.x + dy.y * dy.y + dy.z * dy.z +
                         dz.x * dz.x + dz.y * dz.y + dz.z * dz.z;
                ++count;
            }
    return {std::sqrt(div2 / count), std::sqrt(grad2 / count)};
}

void expect_rejected(const std::function<void(lp::PlumeParams&)>& change, const std::string& field) {
    lp::PlumeParams p;
    change(p);
    try {
        lp::validate(p);
        ADD_FAILURE() << "accepted an invalid " << field;
    } catch (const loopfield::Error& e) {
        EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
    EXPECT_THROW(lp::Solver{p}, loopfield::Error) << field;
    EXPECT_THROW(lp::simulate(p), loopfield::Error) << field;
}

}  // namespace

TEST(PlumeValidate, AcceptsDefaults) {
    EXPECT_NO_THROW(lp::validate(lp::PlumeParams{}));
    EXPECT_NO_THROW(lp::validate(small_params()));
}

TEST(PlumeValidate, RejectsEachInvalidFieldByName) {
    const double nan = std::nan("");
    expect_rejected([](lp::PlumeParams& p) { p.dims.x = 4; }, "dims.x");
    expect_rejected([](lp::PlumeParams& p) { p.dims.y = 0; }, "dims.y");
    expect_rejected([](lp::PlumeParams& p) { p.dims.z = -3; }, "dims.z");
    expect_rejected([](lp::PlumeParams& p) { p.voxel_size = 0.0; }, "voxel_size");
    expect_rejected([&](lp::PlumeParams& p) { p.voxel_size = nan; }, "voxel_size");
    expect_rejected([](lp::PlumeParams& p) { p.frames = 0; }, "frames");
    expect_rejected([](lp::PlumeParams& p) { p.fps = -24; }, "fps");
    expect_rejected([](lp::PlumeParams& p) { p.buoyancy = -1; }, "buoyancy");
    expect_rejected([&](lp::PlumeParams& p) { p.smoke_weight = nan; }, "smoke_weight");
    expect_rejected([](lp::PlumeParams& p) { p.cooling = -0.1; }, "cooling");
    expect_rejected([](lp::PlumeParams& p) { p.smoke_fade = INFINITY; }, "smoke_fade");
    expect_rejected([](lp::PlumeParams& p) { p.vorticity = -1; }, "vorticity");
    expect_rejected([](lp::PlumeParams& p) { p.drag = -1; }, "drag");
    expect_rejected([](lp::PlumeParams& p) { p.advection = lp::Advection(7); }, "advection");
    expect_rejected([](lp::PlumeParams& p) { p.source_radius = 0.6; }, "source_radius");
    expect_rejected([](lp::PlumeParams& p) { p.source_radius = 0.001; }, "source_radius");
    expect_rejected([](lp::PlumeParams& p) { p.source_height = 0; }, "source_height");
    expect_rejected([](lp::PlumeParams& p) { p.source_temperature = -1; }, "source_temperature");
    expect_rejected([](lp::PlumeParams& p) { p.source_density = -1; }, "source_density");
    expect_rejected([](lp::PlumeParams& p) { p.source_speed = -1; }, "source_speed");
    expect_rejected([](lp::PlumeParams& p) { p.turbulence = 1.5; }, "turbulence");
    expect_rejected([](lp::PlumeParams& p) { p.noise_scale = 0; }, "noise_scale");
    expect_rejected([](lp::PlumeParams& p) { p.noise_period = 0; }, "noise_period");
    expect_rejected([](lp::PlumeParams& p) { p.max_cfl = 0; }, "max_cfl");
    expect_rejected([](lp::PlumeParams& p) { p.max_substeps = 0; }, "max_substeps");
    expect_rejected([](lp::PlumeParams& p) { p.pcg_tolerance = 0; }, "pcg_tolerance");
    expect_rejected([](lp::PlumeParams& p) { p.pcg_tolerance = 0.5; }, "pcg_tolerance");
    expect_rejected([](lp::PlumeParams& p) { p.pcg_max_iterations = 0; }, "pcg_max_iterations");
    expect_rejected([](lp::PlumeParams& p) { p.fluctuation_window = 0.5; }, "fluctuation_window");
    expect_rejected([](lp::PlumeParams& p) { p.threads = -1; }, "threads");
}

TEST(PlumeSimulate, SequenceHasTheDocumentedGridAndFrames) {
    const lp::PlumeParams p = small_params(6);
    int calls = 0;
    const lp::PlumeResult r = lp::simulate(p, [&](int done, int total, const lp::FrameStats& s) {
        ++calls;
        EXPECT_EQ(done, calls);
        EXPECT_EQ(total, p.frames);
        EXPECT_EQ(s.frame, done - 1);
    });
    EXPECT_EQ(calls, p.frames);
    EXPECT_EQ(r.sequence.grid.dims, p.dims);
    EXPECT_EQ(r.sequence.grid.origin, glm::dvec3(0.0));
    EXPECT_EQ(r.sequence.grid.voxel_size, p.voxel_size);
    EXPECT_EQ(r.sequence.fps, p.fps);
    ASSERT_EQ(r.sequence.frame_count(), p.frames);
    ASSERT_EQ(r.stats.size(), std::size_t(p.frames));
    EXPECT_NO_THROW(r.sequence.validate());  // sizes, no NaN or Inf
    for (int f = 0; f < p.frames; ++f) EXPECT_NEAR(r.stats[std::size_t(f)].time, (f + 1) / p.fps, 1e-9);
    EXPECT_GT(r.stats.back().max_speed, 0.1);  // the source drives a real flow (world units per second)
}

// After projection the solver's own (MAC) divergence is at the PCG tolerance's level, and the
// output's central-difference divergence is far below that of a field with no projection
// (independent components give sqrt(3/9) = 0.58 of the gradient RMS).
TEST(PlumeProjection, DivergenceSmallRelativeToVelocityGradient) {
    lp::PlumeParams p = small_params();
    lp::Solver solver(p);
    for (int f = 0; f < p.frames; ++f) {
        const lp::FrameStats s = solver.advance_frame();
        EXPECT_LE(s.pcg_residual, p.pcg_tolerance) << "frame " << f;
        EXPECT_LT(s.pcg_iterations, p.pcg_max_iterations) << "frame " << f;
        EXPECT_GT(s.gradient_rms, 0.0);
        EXPECT_LT(s.divergence_rel, 1e-4) << "frame " << f;  // measured <= 1e-5 at tolerance 1e-5
        const CentredDerivatives d = centred_derivatives(solver.grid(), solver.velocity());
        EXPECT_NEAR(d.gradient_rms, s.gradient_rms, 1e-6 * s.gradient_rms);
        EXPECT_NEAR(d.divergence_rms / d.gradient_rms, s.centered_divergence_rel, 1e-6);
        EXPECT_LT(s.centered_divergence_rel, 0.45) << "frame " << f;  // measured 0.34 at frame 0, then 0.11 - 0.18
    }
}

// Odd sides exercise the multigrid's partial coarse cells; the solve must still reach its tolerance.
TEST(PlumeProjection, OddSizedGridReachesTolerance) {
    lp::PlumeParams p = small_params(6);
    p.dims = {9, 11, 13};
    p.source_radius = 0.3;
    const auto r = lp::simulate(p);
    for (const lp::FrameStats& s : r.stats) {
        EXPECT_LE(s.pcg_residual, p.pcg_tolerance) << "frame " << s.frame;
        EXPECT_LT(s.pcg_iterations, 40) << "frame " << s.frame;
        EXPECT_LT(s.divergence_rel, 1e-4) << "frame " << s.frame;
    }
}

TEST(PlumeProjection, LooserToleranceLeavesMoreDivergence) {
    lp::PlumeParams tight = small_params(8), loose = small_params(8);
    loose.pcg_tolerance = 1e-2;
    const auto a = lp::simulate(tight), b = lp::simulate(loose);
    EXPECT_GT(b.stats.back().divergence_rel, 10.0 * a.stats.back().divergence_rel);
    EXPECT_LT(b.stats.back().pcg_iterations, a.stats.back().pcg_iterations);
}

// Closed side walls and floor carry no flow; the open top carries flow both ways, and since the fluid
// is incompressible with no other opening, its net volume flux is zero up to the solver tolerance.
TEST(PlumeBoundaries, NoFlowThroughClosedWallsAndZeroNetFluxThroughTop) {
    lp::PlumeParams p = small_params(48);
    lp::Solver solver(p);
    for (int f = 0; f < p.frames; ++f) {
        const lp::FrameStats s = solver.advance_frame();
        const lp::BoundaryFlux flux = solver.boundary_flux();
        EXPECT_EQ(flux.closed_max, 0.0) << "frame " << f;
        // The net flux is the sum of the cells' remaining divergence times h^3, at most N h^3 RMS(div)
        // (Cauchy-Schwarz); the last term allows for float rounding of the face velocities.
        const double cells = double(p.dims.x) * p.dims.y * p.dims.z;
        const double bound = cells * std::pow(p.voxel_size, 3) * s.divergence_rel * s.gradient_rms;
        EXPECT_LE(std::abs(flux.top_net), 1.01 * bound + 1e-6 * flux.top_abs) << "frame " << f;
    }
    EXPECT_GT(solver.boundary_flux().top_abs, 0.0);  // the plume has reached the top and flows out
}

// Frame 0 starts from rest: its one substep injects exactly the source disc's voxels (documented rule:
// centres within source_radius * min(nx, ny) voxels of the axis, round(source_height * nz) layers).
TEST(PlumeSource, InjectionBookkeepingAndScalarBounds) {
    lp::PlumeParams p = small_params(30);
    p.source_density = 0.8;
    lp::Solver solver(p);
    const double radius = p.source_radius * std::min(p.dims.x, p.dims.y);
    int columns = 0;
    for (int j = 0; j < p.dims.y; ++j)
        for (int i = 0; i < p.dims.x; ++i) {
            const double dx = i + 0.5 - 0.5 * p.dims.x, dy = j + 0.5 - 0.5 * p.dims.y;
            columns += dx * dx + dy * dy <= radius * radius;
        }
    const int layers = int(std::lround(p.source_height * p.dims.z));
    const double voxel_volume = std::pow(p.voxel_size, 3);
    const double first_injection = columns * std::max(layers, 1) * voxel_volume * p.source_density;

    const lp::FrameStats first = solver.advance_frame();
    ASSERT_EQ(first.substeps, 1);
    EXPECT_NEAR(first.smoke_injected, first_injection, 1e-6 * first_injection);
    EXPECT_NEAR(first.smoke, first_injection, 1e-6 * first_injection);

    double injected = first.smoke_injected, worst_ratio = 0.0;
    for (int f = 1; f < p.frames; ++f) {
        const lp::FrameStats s = solver.advance_frame();
        EXPECT_GT(s.smoke_injected, 0.0) << "frame " << f;
        injected += s.smoke_injected;
        // Smoke only fades and leaves, but semi-Lagrangian/MacCormack transport is not mass-conservative
        // (interpolation in the jet above the source gains some): measured at most 1.30 x.
        EXPECT_LE(s.smoke, 1.4 * injected) << "frame " << f;
        worst_ratio = std::max(worst_ratio, s.smoke / injected);
        EXPECT_GT(s.smoke, 0.0);
        const std::vector<float> density = solver.density(), temperature = solver.temperature();
        const float hottest = float(p.source_temperature * (1.0 + p.turbulence));
        for (std::size_t c = 0; c < density.size(); ++c) {
            ASSERT_TRUE(density[c] >= 0.0f && density[c] <= float(p.source_density)) << "voxel " << c;
            ASSERT_TRUE(temperature[c] >= 0.0f && temperature[c] <= hottest) << "voxel " << c;
        }
        EXPECT_LE(s.max_temperature, hottest);
    }
    EXPECT_NO_THROW(loopfield::validate_frame(solver.grid(), solver.velocity(), "plume"));
    std::printf("smoke / cumulative injection: at most %.3f\n", worst_ratio);
}

TEST(PlumeDeterminism, SameSeedBitIdenticalWhateverTheThreadCount) {
    lp::PlumeParams a = small_params(12), b = small_params(12);
    a.threads = 1;
    b.threads = 2;
    const auto ra = lp::simulate(a), rb = lp::simulate(b), rb2 = lp::simulate(b);
    for (int f = 0; f < a.frames; ++f) {
        EXPECT_TRUE(frames_identical(ra.sequence.frames[std::size_t(f)], rb.sequence.frames[std::size_t(f)])) << f;
        EXPECT_TRUE(frames_identical(rb.sequence.frames[std::size_t(f)], rb2.sequence.frames[std::size_t(f)])) << f;
        EXPECT_EQ(ra.stats[std::size_t(f)].pcg_residual, rb.stats[std::size_t(f)].pcg_residual);
        EXPECT_EQ(ra.stats[std::size_t(f)].fluctuation_energy, rb.stats[std::size_t(f)].fluctuation_energy);
    }
    EXPECT_EQ(lp::to_json(ra.stats), lp::to_json(rb.stats));
}

TEST(PlumeDeterminism, DifferentSeedsGiveDifferentFlows) {
    lp::PlumeParams a = small_params(12), b = small_params(12);
    b.seed = 2;
    const auto ra = lp::simulate(a), rb = lp::simulate(b);
    const auto& fa = ra.sequence.frames.back();
    const auto& fb = rb.sequence.frames.back();
    double diff2 = 0, norm2 = 0;
    for (std::size_t c = 0; c < fa.size(); ++c) {
        const glm::vec3 d = fa[c] - fb[c];
        diff2 += double(d.x) * d.x + double(d.y) * d.y + double(d.z) * d.z;
        norm2 += double(fa[c].x) * fa[c].x + double(fa[c].y) * fa[c].y + double(fa[c].z) * fa[c].z;
    }
    EXPECT_GT(std::sqrt(diff2 / norm2), 0.05);  // not a perturbation: a different flow
}

// The flow keeps changing: consecutive late frames differ by a sizeable fraction of their energy.
TEST(PlumeDynamics, LaterFramesKeepChurning) {
    const auto r = lp::simulate(small_params(120));
    const int start = lp::quasi_stationary_start(r.stats);
    EXPECT_LT(start, 80);  // measured 38 on this grid
    for (std::size_t f = std::size_t(start); f < r.stats.size(); ++f) {
        EXPECT_GT(r.stats[f].fluctuation_energy, 0.1 * r.stats[f].kinetic_energy) << "frame " << f;
    }
    const auto& a = r.sequence.frames[100];
    const auto& b = r.sequence.frames[112];
    EXPECT_FALSE(frames_identical(a, b));
}

TEST(PlumeQuasiStationary, DocumentedRuleOnSyntheticStats) {
    EXPECT_THROW(lp::quasi_stationary_start({}), loopfield::Error);
    std::vector<lp::FrameStats> stats(100);
    for (int f = 0; f < 100; ++f) stats[std::size_t(f)].mean_speed = 1.0;
    EXPECT_EQ(lp::quasi_stationary_start(stats), 0);
    // A ramp from 0 reaching the plateau 1.0 at frame 40, with +-5 % alternating churn after it.
    for (int f = 0; f < 100; ++f)
        stats[std::size_t(f)].mean_speed = f < 40 ? f / 40.0 : 1.0 + (f % 2 ? 0.05 : -0.05);
    // Smoothed over 9 frames, the ramp enters the 15 % band around frame 36-37.
    const int start = lp::quasi_stationary_start(stats);
    EXPECT_GE(start, 34);
    EXPECT_LE(start, 40);
    // A late excursion beyond the band moves the start after it.
    for (int f = 70; f < 80; ++f) stats[std::size_t(f)].mean_speed = 2.0;
    EXPECT_GE(lp::quasi_stationary_start(stats), 80);
}

TEST(PlumeJson, RecordsEveryParameterAndKeysCaches) {
    lp::PlumeParams p;
    p.seed = 42;
    p.dims = {20, 30, 40};
    const auto j = nlohmann::json::parse(lp::to_json(p));
    EXPECT_EQ(j.at("seed").get<std::uint64_t>(), 42u);
    EXPECT_EQ(j.at("dims"), nlohmann::json({20, 30, 40}));
    EXPECT_EQ(j.at("advection"), "maccormack");
    for (const char* key : {"voxel_size", "frames", "fps", "buoyancy", "smoke_weight", "cooling", "smoke_fade",
                            "vorticity", "drag", "source_radius", "source_height", "source_temperature",
                            "source_density", "source_speed", "turbulence", "noise_scale", "noise_period", "max_cfl",
                            "max_substeps", "pcg_tolerance", "pcg_max_iterations", "fluctuation_window",
                            "solver_version"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_FALSE(j.contains("threads"));  // results do not depend on it
    lp::PlumeParams q = p;
    q.threads = 7;
    EXPECT_EQ(lp::to_json(p), lp::to_json(q));
    q.seed = 43;
    EXPECT_NE(lp::to_json(p), lp::to_json(q));

    const auto r = lp::simulate(small_params(3));
    const auto stats = nlohmann::json::parse(lp::to_json(r.stats));
    ASSERT_EQ(stats.size(), 3u);
    EXPECT_EQ(stats[2].at("frame"), 2);
    EXPECT_EQ(stats[2].at("pcg_iterations").get<int>(), r.stats[2].pcg_iterations);
}
