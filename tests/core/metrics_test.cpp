#include <cmath>

#include "loopfield/metrics.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {
Sequence uniform_sequence(glm::ivec3 dims, const std::vector<glm::vec3>& per_frame) {
    Sequence s;
    s.grid.dims = dims;
    for (const glm::vec3& v : per_frame) s.frames.emplace_back(s.grid.voxel_count(), v);
    return s;
}
}  // namespace

TEST(Metrics, HandComputedRampAndItsSimpleLoop) {
    // Input: a uniform field vx = f for f = 0..5: every step has RMS 1.
    const Sequence in = uniform_sequence({2, 2, 2}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}, {5, 0, 0}});
    // A simple loop of K = 4 from start 0 jumps from 3 back to 0: a step of 3.
    const Sequence loop = uniform_sequence({2, 2, 2}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}});
    const auto used = frame_pointers(in, 0, 4);
    const LoopMetrics m = measure_loop(in.grid, frame_pointers(loop), used);
    EXPECT_DOUBLE_EQ(m.input_step_rms_median, 1.0);
    EXPECT_DOUBLE_EQ(m.seam_ratio, 3.0);
    EXPECT_EQ(m.worst_step, 3);
    EXPECT_DOUBLE_EQ(m.voxel_peak_ratio, 3.0);
    EXPECT_DOUBLE_EQ(m.energy_retention, 1.0);
    EXPECT_DOUBLE_EQ(m.fluctuation_retention, 1.0);
    // Mean 1.5; the frames nearest it hold 0.25 of the mean fluctuation 1.25.
    EXPECT_DOUBLE_EQ(m.fluctuation_retention_worst, 0.25 / 1.25);
    EXPECT_DOUBLE_EQ(m.divergence_ratio, 1.0);  // 0 / 0: uniform fields have none
    const auto steps = step_rms(in.grid, frame_pointers(loop), true);
    EXPECT_EQ(steps, (std::vector<double>{1, 1, 1, 3}));
}

TEST(Metrics, EnergyAndDivergence) {
    Sequence in;
    in.grid.dims = {4, 1, 1};
    in.grid.voxel_size = 0.5;
    Frame f(4);
    for (int x = 0; x < 4; ++x) f[std::size_t(x)] = glm::vec3(float(x), 0, 0);  // d vx / dx = 1 / 0.5 = 2
    in.frames = {f, f};
    Sequence half = in;
    for (Frame& fr : half.frames)
        for (glm::vec3& v : fr) v *= 0.5f;
    const LoopMetrics m = measure_loop(in.grid, frame_pointers(half), frame_pointers(in));
    EXPECT_DOUBLE_EQ(m.energy_retention, 0.25);
    EXPECT_DOUBLE_EQ(m.divergence_ratio, 0.5);
}

TEST(Metrics, RefusesBadInput) {
    const Sequence in = uniform_sequence({2, 2, 2}, {{0, 0, 0}, {1, 0, 0}});
    const Sequence one = uniform_sequence({2, 2, 2}, {{0, 0, 0}});
    EXPECT_ERROR_WITH(measure_loop(in.grid, frame_pointers(one), frame_pointers(in)), "loop has 1 frames");
    const Sequence other = uniform_sequence({2, 2, 3}, {{0, 0, 0}, {1, 0, 0}});
    EXPECT_ERROR_WITH(measure_loop(in.grid, frame_pointers(in), frame_pointers(other)), "input frame 0 does not match");
    EXPECT_ERROR_WITH(frame_pointers(in, 1, 5), "are not inside");
    Sequence nan = in;
    nan.frames[1][3].y = std::nanf("");
    EXPECT_ERROR_WITH(measure_loop(in.grid, frame_pointers(in), frame_pointers(nan)),
                      "metrics: input frame 1: voxel (1, 1, 0) has vy = nan");
}
