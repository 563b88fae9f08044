#include <algorithm>
#include <random>

#include "loopfield/choose.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

// Independent uniform noise in [-1, 1] per voxel and frame.
Sequence noise_sequence(glm::ivec3 dims, int frames, unsigned seed) {
    Sequence s;
    s.grid.dims = dims;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int f = 0; f < frames; ++f) {
        Frame frame(s.grid.voxel_count());
        for (glm::vec3& v : frame) v = {u(rng), u(rng), u(rng)};
        s.frames.push_back(std::move(frame));
    }
    return s;
}

// A column up z through the centre of a dims.x x dims.y section (unit voxels).
FlowLine column(glm::ivec3 dims) {
    const double cx = 0.5 * dims.x, cy = 0.5 * dims.y;
    return FlowLine{{{cx, cy, 0.5}, {cx, cy, dims.z - 0.5}}};
}

BakeOptions staggered(int K, int blocks, int block_size, FlowLine line) {
    BakeOptions o;
    o.schedule.loop = K;
    o.blocks = blocks;
    o.block_size = block_size;
    o.flowline = std::move(line);
    return o;
}

}  // namespace

TEST(Schedule, BlockTimesScaleByTheStepAndRound) {
    ScheduleOptions s;
    s.loop = 10;
    s.step = 0.5;
    s.seam_blend = 0;
    s.block_times = {0.0, 1.0, 3.0, 7.4};
    const Schedule schedule(s, 4);
    EXPECT_EQ(schedule.phase(0), 0);
    EXPECT_EQ(schedule.phase(1), 1);  // 0.5 rounds away from zero
    EXPECT_EQ(schedule.phase(2), 2);  // 1.5
    EXPECT_EQ(schedule.phase(3), 4);  // 3.7
    EXPECT_EQ(schedule.span(), 4 + 10);

    s.block_times = {0.0, 1.0};
    EXPECT_ERROR_WITH(Schedule(s, 4), "2 block times for 4 blocks");
    s.block_times = {0.0, 2.0, 1.0, 3.0};
    EXPECT_ERROR_WITH(Schedule(s, 4), "block time 2 is 1, block times must be finite, >= 0 and non-decreasing");
}

TEST(FlowLine, PointsAtFractionsOfTheArcLength) {
    const FlowLine line{{{0, 0, 0}, {0, 0, 1}, {0, 3, 1}}};  // length 4
    const auto p = points_at(line, {0.0, 0.125, 0.5, 1.0});
    ASSERT_EQ(p.size(), 4u);
    EXPECT_EQ(p[0], glm::dvec3(0, 0, 0));
    EXPECT_EQ(p[1], glm::dvec3(0, 0, 0.5));
    EXPECT_EQ(p[2], glm::dvec3(0, 1, 1));
    EXPECT_EQ(p[3], glm::dvec3(0, 3, 1));
    EXPECT_ERROR_WITH(points_at(line, {0.5, 0.25}), "position 1 is 0.25");
    EXPECT_ERROR_WITH(points_at(line, {1.5}), "position 0 is 1.5");

    Grid g;
    g.dims = {1, 4, 2};
    // The block of one voxel at (0, 1, 1), continuous index (-0.5, 0.5, 0.5): voxel floor(u + 1/2).
    EXPECT_EQ(place_blocks(g, line, 2, 1, {0.0, 0.5})[1].begin, glm::ivec3(0, 1, 1));
    EXPECT_ERROR_WITH(place_blocks(g, line, 3, 1, {0.0, 0.5}), "2 positions for 3 blocks");
}

TEST(Choose, NothingToChooseReadsNoFrames) {
    const Sequence in = noise_sequence({4, 4, 8}, 30, 1);
    SequenceSource source(in);
    const BakeOptions o = staggered(10, 5, 3, column(in.grid.dims));
    const Choice c = choose(source, o);
    EXPECT_EQ(c.frames_read, 0);
    EXPECT_TRUE(c.summary().empty());
    const BakePlan plan = plan_bake(source, o);
    EXPECT_EQ(plan.schedule().options().step, BakePlan(in.grid, o, 30).schedule().options().step);
}

TEST(Choose, PlanRefusesChoicesNotMade) {
    Grid g;
    g.dims = {4, 4, 8};
    BakeOptions o = staggered(10, 5, 3, column(g.dims));
    o.phase = Phase::flow;
    EXPECT_ERROR_WITH(BakePlan(g, o, 40), "the flow phase's block times are not chosen");
    o = staggered(10, 5, 3, column(g.dims));
    o.placement = Placement::adaptive;
    EXPECT_ERROR_WITH(BakePlan(g, o, 40), "the adaptive block positions are not chosen");
    o = staggered(10, 5, 3, column(g.dims));
    o.search.start = true;
    EXPECT_ERROR_WITH(BakePlan(g, o, 40), "the loop search is not done");
    o.search = {};
    o.schedule.kind = ScheduleKind::simple;
    o.phase = Phase::flow;
    EXPECT_ERROR_WITH(BakePlan(g, o, 40), "apply to the staggered schedule, not simple");
}

TEST(Choose, FlowPhaseIsTheTravelTimeAtTheMeanSpeed) {
    // Speed 2 voxels per second below z = 8 and 4 above, at 10 frames per second, plus noise that
    // averages out: 8 voxels at 2/s and 8 at 4/s take 4 + 2 = 6 seconds, 60 frames.
    Sequence in = noise_sequence({5, 5, 17}, 40, 2);
    in.fps = 10.0;
    for (Frame& f : in.frames)
        for (int z = 0; z < 17; ++z)
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 5; ++x) f[in.grid.index(x, y, z)] += glm::vec3(0.0f, 0.0f, z < 8 ? 2.0f : 4.0f);
    // The line from voxel centre z = 0 to z = 16, 17 blocks one voxel apart.
    BakeOptions o = staggered(10, 17, 3, FlowLine{{{2.5, 2.5, 0.5}, {2.5, 2.5, 16.5}}});
    o.phase = Phase::flow;
    o.schedule.seam_blend = 0;
    SequenceSource source(in);
    Choice c;
    const BakePlan plan = plan_bake(source, o, {}, &c);
    EXPECT_EQ(c.frames_read, 40);
    // The noise's mean over 40 frames is not exactly zero, and the speed steps inside one interval.
    EXPECT_NEAR(c.travel_frames, 60.0, 2.0);
    const std::vector<double>& t = c.options.schedule.block_times;
    ASSERT_EQ(t.size(), 17u);
    EXPECT_EQ(t[0], 0.0);
    EXPECT_NEAR(t[4], 20.0, 1.0);  // 4 voxels at 2/s: 2 s
    EXPECT_NEAR(t[16] - t[12], 10.0, 1.0);  // 4 voxels at 4/s: 1 s
    // Fitted into the 30 spare frames: phases round(step * T), monotone, the last at 30.
    EXPECT_NEAR(plan.schedule().options().step, 30.0 / c.travel_frames, 1e-12);
    for (int i = 1; i < 17; ++i) EXPECT_LE(plan.schedule().phase(i - 1), plan.schedule().phase(i));
    EXPECT_EQ(plan.schedule().phase(16), 30);
    EXPECT_NE(c.summary().find("phase flow: the flow takes"), std::string::npos);
}

TEST(Choose, FlowPhaseNeedsMotion) {
    Sequence in = noise_sequence({4, 4, 8}, 20, 3);
    for (Frame& f : in.frames) std::fill(f.begin(), f.end(), glm::vec3(0.0f));
    BakeOptions o = staggered(10, 5, 3, column(in.grid.dims));
    o.phase = Phase::flow;
    SequenceSource source(in);
    EXPECT_ERROR_WITH(choose(source, o), "velocity along the flow line is zero");
}

TEST(Choose, LoopSearchFindsAPlantedLowMismatchStart) {
    // Noise, except that from frame 13 on the frames repeat after K = 10 frames for as long as
    // the staircase and seam blend read: start 13 is the one place the loop closes exactly.
    Sequence in = noise_sequence({6, 6, 12}, 60, 4);
    BakeOptions o = staggered(10, 6, 4, column(in.grid.dims));
    o.schedule.step = 1.0;
    o.schedule.seam_blend = 3;
    o.search.start = true;
    for (int f = 13; f < 13 + 5 + 3; ++f) in.frames[std::size_t(f + 10)] = in.frames[std::size_t(f)];
    SequenceSource source(in);
    Choice c;
    const BakePlan plan = plan_bake(source, o, {}, &c);
    EXPECT_EQ(plan.schedule().options().start, 13);
    EXPECT_EQ(plan.frame_count(), 10);
    EXPECT_EQ(c.candidates, 60 - (5 + 10 + 3) + 1);  // starts 0..42 fit
    EXPECT_LT(c.mismatch_ratio, 1e-6);
    EXPECT_NE(c.summary().find("loop search: start 13, K = 10"), std::string::npos);
    EXPECT_FALSE(plan.options().search.active());
}

TEST(Choose, LoopSearchFindsTheInputsPeriod) {
    // Frames repeat with period 23 (a noise sequence of 23 frames, tiled): K = 23 of [15, 30]
    // closes the loop at every start, and the earliest start wins the tie.
    const Sequence period = noise_sequence({5, 5, 10}, 23, 5);
    Sequence in = period;
    in.frames.clear();
    for (int f = 0; f < 80; ++f) in.frames.push_back(period.frames[std::size_t(f % 23)]);
    BakeOptions o = staggered(20, 5, 3, column(in.grid.dims));
    o.search = {true, 15, 30};
    SequenceSource source(in);
    const Choice c = choose(source, o);
    EXPECT_EQ(c.options.schedule.loop, 23);
    EXPECT_EQ(c.options.schedule.start, 0);
    EXPECT_LT(c.mismatch_ratio, 1e-6);

    o.search = {false, 30, 15};
    EXPECT_ERROR_WITH(choose(source, o), "K range [30, 15] is not 2 <= MIN <= MAX");
    o.search = {false, 70, 79};
    EXPECT_ERROR_WITH(choose(source, o), "with K in [70, 79] fits the input's 80 frames");
}

TEST(Choose, LoopSearchWorksForTheSimpleLoop) {
    Sequence in = noise_sequence({4, 4, 4}, 40, 6);
    in.frames[31] = in.frames[19];  // start 19, K = 12: frame 31 follows frame 30 as 19 would
    BakeOptions o;
    o.schedule.kind = ScheduleKind::simple;
    o.schedule.loop = 12;
    o.search.start = true;
    SequenceSource source(in);
    EXPECT_EQ(plan_bake(source, o).schedule().options().start, 19);
}

TEST(Choose, AdaptivePlacementIsDenserWhereTheLoopMismatches) {
    // The lower half of the column repeats every K = 10 frames (no mismatch across the loop), the
    // upper half is noise: the blocks crowd into the upper half.
    const glm::ivec3 dims{4, 4, 40};
    Sequence in = noise_sequence(dims, 40, 7);
    for (int f = 10; f < 40; ++f)
        for (int z = 0; z < 20; ++z)
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) {
                    const std::size_t v = in.grid.index(x, y, z);
                    in.frames[std::size_t(f)][v] = in.frames[std::size_t(f % 10)][v];
                }
    BakeOptions o = staggered(10, 21, 3, column(dims));
    o.placement = Placement::adaptive;
    SequenceSource source(in);
    Choice c;
    const BakePlan plan = plan_bake(source, o, {}, &c);
    const std::vector<double>& p = c.options.block_positions;
    ASSERT_EQ(p.size(), 21u);
    EXPECT_EQ(p.front(), 0.0);
    EXPECT_EQ(p.back(), 1.0);
    EXPECT_TRUE(std::is_sorted(p.begin(), p.end()));
    const auto upper = std::count_if(p.begin(), p.end(), [](double u) { return u > 0.5; });
    EXPECT_GE(upper, 13);  // density 1 below, about 3 above (mismatch twice its mean there)
    EXPECT_EQ(plan.blocks()[20].center, column(dims).points.back());
    EXPECT_NE(c.summary().find("placement adaptive"), std::string::npos);
}
