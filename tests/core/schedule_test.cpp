#include "loopfield/schedule.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {
// The paper's staircase: no seam blend.
ScheduleOptions staggered(int K, int start = 0, double step = 1.0) {
    ScheduleOptions o;
    o.seam_blend = 0;
    o.kind = ScheduleKind::staggered;
    o.loop = K;
    o.start = start;
    o.step = step;
    return o;
}
}  // namespace

TEST(Schedule, PaperFigure3Table) {
    // n = 4 blocks, K = 3, step 1: the paper's staircase. Rows: output frame t; columns: block.
    const Schedule s(staggered(3), 4);
    const int expected[3][4] = {
        {0, 3, 3, 3},
        {1, 1, 4, 4},
        {2, 2, 2, 5},
    };
    for (int t = 0; t < 3; ++t)
        for (int i = 0; i < 4; ++i) EXPECT_EQ(s.block_frame(i, t), expected[t][i]) << "t " << t << " block " << i;
    EXPECT_EQ(s.span(), 6);
    EXPECT_EQ(s.required_frames(), 6);
}

TEST(Schedule, FramesNeededIsNPlusKMinusOne) {
    for (int n : {1, 2, 4, 50, 73})
        for (int K : {2, 3, 60, 100}) {
            const Schedule s(staggered(K), n);
            EXPECT_EQ(s.span(), n + K - 1) << "n " << n << " K " << K;
            EXPECT_EQ(Schedule(staggered(K, 7), n).required_frames(), 7 + n + K - 1);
        }
    ScheduleOptions simple;
    simple.kind = ScheduleKind::simple;
    simple.loop = 10;
    simple.start = 5;
    EXPECT_EQ(Schedule(simple, 0).required_frames(), 15);
    ScheduleOptions fade = simple;
    fade.kind = ScheduleKind::crossfade;
    fade.blend = 4;
    EXPECT_EQ(Schedule(fade, 0).required_frames(), 19);
    fade.blend = 0;  // default K / 2
    EXPECT_EQ(Schedule(fade, 0).options().blend, 5);
}

TEST(Schedule, NonIntegerStepRoundsPhases) {
    const Schedule s(staggered(10, 0, 0.5), 6);  // round(i / 2), halves away from zero
    const int phases[6] = {0, 1, 1, 2, 2, 3};
    for (int i = 0; i < 6; ++i) EXPECT_EQ(s.phase(i), phases[i]);
    EXPECT_EQ(s.span(), 3 + 10);
}

TEST(Schedule, EveryScheduleIsPeriodic) {
    for (ScheduleKind kind : {ScheduleKind::simple, ScheduleKind::crossfade, ScheduleKind::staggered}) {
        ScheduleOptions o = staggered(7, 3, 1.5);
        o.kind = kind;
        o.blend = 3;
        const Schedule s(o, 9);
        for (long long t = -30; t < 30; ++t) {
            EXPECT_EQ(s.global_recipe(t), s.global_recipe(t + 7)) << to_string(kind) << " t " << t;
            for (int i = 0; i < 9; ++i) {
                EXPECT_EQ(s.block_frame(i, t), s.block_frame(i, t + 7)) << to_string(kind);
                EXPECT_EQ(s.block_frame(i, t), s.block_frame(i, t - 21)) << to_string(kind);
                // Every frame read lies inside the span.
                EXPECT_GE(s.block_frame(i, t), o.start);
                EXPECT_LT(s.block_frame(i, t), s.required_frames());
            }
        }
    }
}

TEST(Schedule, AdjacentBlocksAgreeExceptAtALoopInstant) {
    const int K = 12, n = 20;
    const Schedule s(staggered(K), n);
    for (int t = 0; t < K; ++t)
        for (int i = 0; i + 1 < n; ++i) {
            const bool agree = s.block_frame(i, t) == s.block_frame(i + 1, t);
            // On the last frame before block i + 1 loops (its next step jumps back K - 1), it reads
            // K frames ahead of block i; at every other frame the two read the same frame.
            const bool loop_instant = positive_mod(t + 1 - s.phase(i + 1), K) == 0;
            EXPECT_EQ(agree, !loop_instant) << "t " << t << " blocks " << i << ", " << i + 1;
            if (!agree) EXPECT_EQ(s.block_frame(i + 1, t) - s.block_frame(i, t), K);
        }
    // Every block itself steps by one frame except once per period, where it jumps back K - 1.
    for (int i = 0; i < n; ++i) {
        int jumps = 0;
        for (int t = 0; t < K; ++t) {
            const int d = s.block_frame(i, t + 1) - s.block_frame(i, t);
            if (d == 1) continue;
            EXPECT_EQ(d, 1 - K);
            ++jumps;
        }
        EXPECT_EQ(jumps, 1) << "block " << i;
    }
}

TEST(Schedule, CrossfadeWrapIsAnOrdinaryStep) {
    ScheduleOptions o;
    o.kind = ScheduleKind::crossfade;
    o.loop = 8;
    o.blend = 4;
    o.start = 2;
    const Schedule s(o, 0);
    // out(K-1) reads in(start + K - 1) alone; out(0) reads in(start + K) alone: one ordinary input step.
    EXPECT_EQ(s.global_recipe(7), (std::vector<FrameWeight>{{9, 1.0f}}));
    EXPECT_EQ(s.global_recipe(0), (std::vector<FrameWeight>{{10, 1.0f}}));
    EXPECT_EQ(s.global_recipe(1), (std::vector<FrameWeight>{{3, 0.25f}, {11, 0.75f}}));
    EXPECT_EQ(s.global_recipe(3), (std::vector<FrameWeight>{{5, 0.75f}, {13, 0.25f}}));
    EXPECT_EQ(s.global_recipe(4), (std::vector<FrameWeight>{{6, 1.0f}}));
}

TEST(Schedule, RefusesBadOptions) {
    EXPECT_ERROR_WITH(Schedule(staggered(1), 4), "loop length K is 1");
    EXPECT_ERROR_WITH(Schedule(staggered(5, -1), 4), "start frame is -1");
    EXPECT_ERROR_WITH(Schedule(staggered(5, 0, -1.0), 4), "step is -1");
    EXPECT_ERROR_WITH(Schedule(staggered(5), 0), "at least one block");
    ScheduleOptions fade;
    fade.kind = ScheduleKind::crossfade;
    fade.loop = 6;
    fade.blend = 7;
    EXPECT_ERROR_WITH(Schedule(fade, 0), "blend length is 7");
    EXPECT_ERROR_WITH(parse_schedule_kind("bounce"), "'bounce' is not one of");
    EXPECT_ERROR_WITH(Schedule(staggered(5), 3).phase(3), "block 3 out of range");
}

TEST(Schedule, PhaseRecipeOfABlockPhaseIsItsFrame) {
    ScheduleOptions o = staggered(7, 3);
    const Schedule s(o, 5);
    for (int b = 0; b < 5; ++b)
        for (long long t = -9; t < 20; ++t) {
            FrameWeight parts[2];
            ASSERT_EQ(s.phase_recipe(double(s.phase(b)), t, parts), 1);
            EXPECT_EQ(parts[0].frame, s.block_frame(b, t)) << b << " " << t;
            EXPECT_EQ(parts[0].weight, 1.0f);
        }
}

TEST(Schedule, SeamBlendPassesFromFrameFToFMinusKOverBFrames) {
    ScheduleOptions o = staggered(10, 2);
    o.seam_blend = 4;
    const Schedule s(o, 3);
    EXPECT_EQ(s.span(), 2 + 10 + 4);  // max phase 2 + K + B
    // A voxel whose loop instant is 2: just before it reads start + 2 + K - 1 = 13, at the instant
    // the frame K later than the one it starts on (continuing), then blends towards 4, 5, ... .
    const double phase = 2.0;
    auto at = [&](long long t) {
        FrameWeight parts[2];
        const int n = s.phase_recipe(phase, t, parts);
        return std::vector<FrameWeight>(parts, parts + n);
    };
    EXPECT_EQ(at(1), (std::vector<FrameWeight>{{13, 1.0f}}));
    EXPECT_EQ(at(2), (std::vector<FrameWeight>{{14, 1.0f}}));
    EXPECT_EQ(at(3), (std::vector<FrameWeight>{{5, 0.25f}, {15, 0.75f}}));
    EXPECT_EQ(at(4), (std::vector<FrameWeight>{{6, 0.5f}, {16, 0.5f}}));
    EXPECT_EQ(at(5), (std::vector<FrameWeight>{{7, 0.75f}, {17, 0.25f}}));
    EXPECT_EQ(at(6), (std::vector<FrameWeight>{{8, 1.0f}}));
    EXPECT_EQ(at(11), at(1));  // periodic
    // Every frame read lies inside the span, for real phases too.
    for (double p : {0.0, 0.3, 1.7, 2.0})
        for (long long t = 0; t < 10; ++t) {
            FrameWeight parts[2];
            const int n = s.phase_recipe(p, t, parts);
            float sum = 0.0f;
            for (int i = 0; i < n; ++i) {
                EXPECT_GE(parts[i].frame, o.start);
                EXPECT_LT(parts[i].frame, s.required_frames());
                sum += parts[i].weight;
            }
            EXPECT_FLOAT_EQ(sum, 1.0f);
        }
}

TEST(Schedule, RefusesASeamBlendLongerThanTheLoop) {
    ScheduleOptions o = staggered(10);
    o.seam_blend = 11;
    EXPECT_ERROR_WITH(Schedule(o, 3), "seam blend is 11 frames, must be in [0, K = 10]");
    o.seam_blend = -2;
    EXPECT_ERROR_WITH(Schedule(o, 3), "seam blend is -2");
    o.seam_blend = ScheduleOptions::default_seam_blend;
    EXPECT_EQ(Schedule(o, 3).options().seam_blend, 7);  // 2K/3, rounded
    o.step = ScheduleOptions::fit_step;
    EXPECT_ERROR_WITH(Schedule(o, 3), "needs the input's frame count");
}
