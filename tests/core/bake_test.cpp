#include <atomic>
#include <cmath>
#include <cstring>
#include <random>

#include <glm/geometric.hpp>

#include "loopfield/bake.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

// Input frame f has velocity (f, 10 * f + x, 100 * f + z) at voxel (x, y, z): every value tells
// which frame and voxel it came from.
Sequence tagged_sequence(glm::ivec3 dims, int frames) {
    Sequence s;
    s.grid.dims = dims;
    for (int f = 0; f < frames; ++f) {
        Frame frame(s.grid.voxel_count());
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x)
                    frame[s.grid.index(x, y, z)] = glm::vec3(float(f), float(10 * f + x), float(100 * f + z));
        s.frames.push_back(frame);
    }
    return s;
}

// The paper's loop; tests of the other options set them on top.
BakeOptions staggered_options(int K, int blocks, int block_size, FlowLine line) {
    BakeOptions o = BakeOptions::paper();
    o.schedule.kind = ScheduleKind::staggered;
    o.schedule.loop = K;
    o.blocks = blocks;
    o.block_size = block_size;
    o.flowline = std::move(line);
    return o;
}

}  // namespace

TEST(Bake, SimpleCopiesFramesStartPlusT) {
    const Sequence in = tagged_sequence({3, 2, 2}, 12);
    BakeOptions o;
    o.schedule.kind = ScheduleKind::simple;
    o.schedule.loop = 5;
    o.schedule.start = 4;
    const Sequence out = bake_sequence(in, o);
    ASSERT_EQ(out.frame_count(), 5);
    for (int t = 0; t < 5; ++t) EXPECT_EQ(out.frames[t], in.frames[4 + t]) << t;
}

TEST(Bake, AveragingIsExactOnATwoBlockOverlap) {
    // A 6 x 1 x 1 row, two blocks of 4 voxels centred at x = 1.5 and x = 3.5 (world):
    // block 0 covers voxels 0..3, block 1 covers 2..5; voxels 2 and 3 are shared.
    const Sequence in = tagged_sequence({6, 1, 1}, 8);
    BakeOptions o = staggered_options(4, 2, 4, FlowLine{{{1.5, 0.5, 0.5}, {3.5, 0.5, 0.5}}});
    const BakePlan plan(in.grid, o);
    EXPECT_EQ(plan.blocks()[0].begin.x, 0);
    EXPECT_EQ(plan.blocks()[0].end.x, 4);
    EXPECT_EQ(plan.blocks()[1].begin.x, 2);
    EXPECT_EQ(plan.blocks()[1].end.x, 6);
    EXPECT_EQ(plan.uncovered_voxels(), 0u);
    // Three cover groups hold voxels: {0} for x in 0..1, {0, 1} for 2..3, {1} for 4..5.
    std::vector<std::size_t> sizes;
    for (std::size_t g = 0; g < plan.group_count(); ++g)
        if (plan.group_size(g)) sizes.push_back(plan.group_size(g));
    EXPECT_EQ(sizes, (std::vector<std::size_t>{2, 2, 2}));
    EXPECT_EQ(plan.voxel_groups()[0], plan.voxel_groups()[1]);
    EXPECT_NE(plan.voxel_groups()[1], plan.voxel_groups()[2]);
    EXPECT_EQ(plan.recipe(plan.voxel_groups()[2], 0), (std::vector<FrameWeight>{{0, 0.5f}, {4, 0.5f}}));
    const Sequence out = bake_sequence(in, o);
    // Output frame 0: block 0 reads frame 0, block 1 (phase 1) reads 1 + (-1 mod 4) = 4.
    for (int x = 0; x < 6; ++x) {
        const glm::vec3 v = out.frames[0][std::size_t(x)];
        if (x < 2) EXPECT_EQ(v, in.frames[0][std::size_t(x)]) << x;
        else if (x >= 4) EXPECT_EQ(v, in.frames[4][std::size_t(x)]) << x;
        else EXPECT_EQ(v, 0.5f * in.frames[0][std::size_t(x)] + 0.5f * in.frames[4][std::size_t(x)]) << x;
    }
    // Output frame 1: both read frame 1, so the shared voxels are exact copies, not averages of copies.
    for (int x = 0; x < 6; ++x) EXPECT_EQ(out.frames[1][std::size_t(x)], in.frames[1][std::size_t(x)]) << x;
}

TEST(Bake, FillModesOnAHandMadeGrid) {
    // 10 x 1 x 1; one block of 2 voxels at x in [0, 2) (centre 1.0) and one at [6, 8) (centre 7.0).
    const Sequence in = tagged_sequence({10, 1, 1}, 8);
    BakeOptions o = staggered_options(3, 2, 2, FlowLine{{{1.0, 0.5, 0.5}, {7.0, 0.5, 0.5}}});
    o.schedule.step = 2.0;  // phases 0 and 2
    o.schedule.start = 1;
    for (Fill fill : {Fill::zero, Fill::simple, Fill::nearest}) {
        o.fill = fill;
        const BakePlan plan(in.grid, o);
        EXPECT_EQ(plan.uncovered_voxels(), 6u);
        const Sequence out = bake_sequence(in, o);
        for (int t = 0; t < 3; ++t) {
            const int f0 = 1 + t;                      // block 0, phase 0
            const int f1 = 1 + 2 + (t + 1) % 3;        // block 1, phase 2: 2 + ((t - 2) mod 3)
            for (int x = 0; x < 10; ++x) {
                const glm::vec3 got = out.frames[t][std::size_t(x)];
                if (x < 2) { EXPECT_EQ(got, in.frames[f0][std::size_t(x)]); continue; }
                if (x >= 6 && x < 8) { EXPECT_EQ(got, in.frames[f1][std::size_t(x)]); continue; }
                glm::vec3 want(0.0f);
                if (fill == Fill::simple) want = in.frames[1 + t][std::size_t(x)];
                // Voxel centre x + 0.5 is nearer to block 0's centre 1.0 than to block 1's 7.0 for x <= 3.
                if (fill == Fill::nearest) want = in.frames[x <= 3 ? f0 : f1][std::size_t(x)];
                EXPECT_EQ(got, want) << to_string(fill) << " t " << t << " x " << x;
            }
        }
    }
}

TEST(Bake, NearestFillBreaksTiesToTheLowerIndex) {
    // Block centres at 1.0 and 6.0: voxel 3 (centre 3.5) is 2.5 from both.
    const Sequence in = tagged_sequence({8, 1, 1}, 8);
    BakeOptions o = staggered_options(3, 2, 2, FlowLine{{{1.0, 0.5, 0.5}, {6.0, 0.5, 0.5}}});
    const Sequence out = bake_sequence(in, o);
    // Output frame 0: block 0 reads frame 0, block 1 reads 1 + (-1 mod 3) = 3.
    EXPECT_EQ(out.frames[0][3], in.frames[0][3]);
    EXPECT_EQ(out.frames[0][4], in.frames[3][4]);
}

TEST(Bake, StaggeredCopiesInputsAlongTheStaircase) {
    // Every voxel of the output equals the input frame its cover set reads (one block each here).
    const Sequence in = tagged_sequence({4, 4, 16}, 30);
    BakeOptions o = staggered_options(6, 4, 4, FlowLine{{{2, 2, 2}, {2, 2, 14}}});
    const BakePlan plan(in.grid, o);
    EXPECT_EQ(plan.required_frames(), 4 + 6 - 1);
    const Sequence out = bake_sequence(in, o);
    for (int t = 0; t < 6; ++t)
        for (int i = 0; i < 4; ++i) {
            const Block& b = plan.blocks()[std::size_t(i)];
            const std::size_t v = in.grid.index(b.begin.x, b.begin.y, b.begin.z);
            EXPECT_EQ(out.frames[t][v].x, float(plan.schedule().block_frame(i, t))) << "t " << t << " block " << i;
        }
}

TEST(Bake, BitIdenticalForAnyThreadCount) {
    Sequence in = tagged_sequence({13, 11, 17}, 25);
    for (auto& frame : in.frames)
        for (std::size_t v = 0; v < frame.size(); ++v) frame[v] *= glm::vec3(0.37f + 0.001f * float(v % 97));
    BakeOptions o = staggered_options(8, 9, 5, FlowLine{{{1, 1, 1}, {12, 10, 16}}});
    o.threads = 1;
    const Sequence one = bake_sequence(in, o);
    for (int threads : {2, 8}) {
        o.threads = threads;
        const Sequence many = bake_sequence(in, o);
        for (int t = 0; t < 8; ++t)
            ASSERT_EQ(0, std::memcmp(one.frames[t].data(), many.frames[t].data(), one.frames[t].size() * 12))
                << threads << " threads, frame " << t;
    }
}

TEST(Bake, StreamsReadingOnlyTheFramesEachOutputFrameNeeds) {
    // A source that counts how many frames it holds out at once.
    struct CountingSource : FrameSource {
        Sequence seq;
        int live_max = 0;
        std::shared_ptr<int> live = std::make_shared<int>(0);
        const Grid& grid() const override { return seq.grid; }
        double fps() const override { return seq.fps; }
        int frame_count() const override { return seq.frame_count(); }
        std::shared_ptr<const Frame> load(int index) override {
            auto counter = live;
            ++*counter;
            live_max = std::max(live_max, *counter);
            auto frame = std::make_shared<Frame>(seq.frames[std::size_t(index)]);
            return std::shared_ptr<const Frame>(frame.get(), [frame, counter](const Frame*) { --*counter; });
        }
    } source;
    source.seq = tagged_sequence({4, 4, 32}, 60);
    const BakePlan plan(source.grid(), staggered_options(20, 16, 4, FlowLine{{{2, 2, 1}, {2, 2, 31}}}));
    int frames = 0;
    bake(source, plan, [&](int t, const Frame&) { EXPECT_EQ(t, frames++); });
    EXPECT_EQ(frames, 20);
    EXPECT_LE(source.live_max, 2);  // frames start + t and start + t + K only
}

TEST(Bake, RefusesShortInputsNaNAndMismatchedGrids) {
    Sequence in = tagged_sequence({4, 4, 8}, 10);
    BakeOptions o = staggered_options(6, 8, 2, FlowLine{{{2, 2, 0}, {2, 2, 8}}});
    EXPECT_ERROR_WITH(bake_sequence(in, o), "the plan needs 13 input frames (start 0 + span 13), the input has 10");
    o.blocks = 2;
    in.frames[6][in.grid.index(1, 2, 3)].x = std::nanf("");
    EXPECT_ERROR_WITH(bake_sequence(in, o), "input frame 6: voxel (1, 2, 3) has vx = nan");
    in.frames[6][in.grid.index(1, 2, 3)].x = 0.0f;
    // Tested on the bake's threads, named the same.
    o.threads = 3;
    in.frames[6][in.grid.index(3, 3, 7)].y = std::numeric_limits<float>::infinity();
    EXPECT_ERROR_WITH(bake_sequence(in, o), "input frame 6: voxel (3, 3, 7) has vy = inf");
    in.frames[6][in.grid.index(3, 3, 7)].y = 0.0f;
    o.threads = 0;
    const BakePlan plan(in.grid, o);
    Sequence other = tagged_sequence({4, 4, 9}, 10);
    SequenceSource src(other);
    EXPECT_ERROR_WITH(bake(src, plan, [](int, const Frame&) {}), "input grid (4 x 4 x 9 voxels");
    o.blocks = 0;
    EXPECT_ERROR_WITH(BakePlan(in.grid, o), "count is 0");
    o.blocks = 2;
    o.threads = -1;
    EXPECT_ERROR_WITH(BakePlan(in.grid, o), "thread count");
    EXPECT_ERROR_WITH(parse_fill("mirror"), "'mirror' is not one of zero, simple, nearest");
}

TEST(Bake, SimpleAndCrossfadeNeedNoFlowLine) {
    const Sequence in = tagged_sequence({2, 2, 2}, 20);
    BakeOptions o;
    o.schedule.kind = ScheduleKind::crossfade;
    o.schedule.loop = 6;
    o.schedule.blend = 3;
    o.blocks = 0;  // ignored
    const Sequence out = bake_sequence(in, o);
    EXPECT_EQ(out.frames[0], in.frames[6]);
    EXPECT_EQ(out.frames[5], in.frames[5]);
    EXPECT_EQ(out.frames[1][0], (1.0f / 3.0f) * in.frames[1][0] + (1.0f - 1.0f / 3.0f) * in.frames[7][0]);
}

TEST(Bake, CancelStopsWithCancelled) {
    const Sequence in = tagged_sequence({2, 2, 2}, 20);
    BakeOptions o;
    o.schedule.kind = ScheduleKind::simple;
    o.schedule.loop = 10;
    std::atomic<bool> cancel{false};
    int seen = 0;
    const BakePlan plan(in.grid, o);
    SequenceSource src(in);
    EXPECT_THROW(bake(src, plan, [&](int, const Frame&) { if (++seen == 3) cancel = true; },
                      {[](int, int) {}, &cancel}),
                 Cancelled);
    EXPECT_EQ(seen, 3);
    // A stop asked for at the last frame is honoured too: no loop is returned as if complete.
    cancel = false;
    seen = 0;
    EXPECT_THROW(bake(src, plan, [&](int, const Frame&) { ++seen; },
                      {[&](int done, int total) { if (done == total) cancel = true; }, &cancel}),
                 Cancelled);
    EXPECT_EQ(seen, 10);
}

TEST(Bake, PaperOptionsAreThePapersLoop) {
    const BakeOptions paper = BakeOptions::paper();
    EXPECT_EQ(paper.overlap, Overlap::average);
    EXPECT_EQ(paper.fill, Fill::nearest);
    EXPECT_EQ(paper.schedule.seam_blend, 0);
    EXPECT_FALSE(paper.keep_variance);
    EXPECT_EQ(parse_overlap("smooth"), Overlap::smooth);
    EXPECT_EQ(parse_fill("blend"), Fill::blend);
    EXPECT_ERROR_WITH(parse_overlap("max"), "'max' is not one of average, smooth");
}

TEST(Bake, EveryOptionReturnsAConstantInputUnchanged) {
    // Blends of identical frames return the frame: the options move the loop instant, never the values.
    Sequence in;
    in.grid.dims = {6, 5, 12};
    in.frames.assign(40, Frame(in.grid.voxel_count(), glm::vec3(0.25f, -1.5f, 3.0f)));
    for (Overlap overlap : {Overlap::average, Overlap::smooth})
        for (Fill fill : {Fill::simple, Fill::nearest, Fill::blend})
            for (int seam_blend : {0, 5})
                for (bool keep : {false, true}) {
                    BakeOptions o = staggered_options(10, 8, 3, FlowLine{{{3, 2.5, 0.5}, {3, 2.5, 11.5}}});
                    o.overlap = overlap;
                    o.fill = fill;
                    o.schedule.seam_blend = seam_blend;
                    o.keep_variance = keep;
                    const Sequence out = bake_sequence(in, o);
                    for (const Frame& f : out.frames)
                        for (const glm::vec3& v : f) {
                            ASSERT_NEAR(v.x, 0.25f, 1e-6f) << to_string(overlap) << " " << to_string(fill);
                            ASSERT_NEAR(v.y, -1.5f, 1e-6f);
                            ASSERT_NEAR(v.z, 3.0f, 1e-6f);
                        }
                }
}

TEST(Bake, SmoothPhasesVarySlowlyAndStayInTheBlocksRange) {
    // A line up z through a 12 x 12 x 40 grid, 20 blocks of 6 voxels: one phase per 2 voxels.
    Grid g;
    g.dims = {12, 12, 40};
    BakeOptions o = staggered_options(30, 20, 6, FlowLine{{{6, 6, 1}, {6, 6, 39}}});
    o.overlap = Overlap::smooth;
    o.fill = Fill::blend;
    const BakePlan plan(g, o);
    EXPECT_EQ(plan.group_size(plan.phase_group()), g.voxel_count());
    const std::vector<float>& phase = plan.voxel_phases();
    float largest_step = 0.0f;
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const float p = phase[g.index(x, y, z)];
                ASSERT_GE(p, 0.0f);
                ASSERT_LE(p, 19.0f);
                if (x + 1 < g.dims.x) largest_step = std::max(largest_step, std::abs(phase[g.index(x + 1, y, z)] - p));
                if (y + 1 < g.dims.y) largest_step = std::max(largest_step, std::abs(phase[g.index(x, y + 1, z)] - p));
                if (z + 1 < g.dims.z) largest_step = std::max(largest_step, std::abs(phase[g.index(x, y, z + 1)] - p));
            }
    // Along the line the phase rises by 19 over 38 voxels; the smooth field never steps by a whole frame.
    EXPECT_LT(largest_step, 0.75f);
    EXPECT_GT(largest_step, 0.3f);
    // Nearest fill with the average overlap keeps hard boundaries: phase groups are absent.
    EXPECT_EQ(BakePlan(g, staggered_options(30, 20, 6, FlowLine{{{6, 6, 1}, {6, 6, 39}}})).phase_group(), UINT32_MAX);
}

TEST(Bake, SmoothLoopIsPeriodicAndCopiesInputAwayFromItsInstant) {
    // Each output voxel reads start + t + jK; away from its instant (and the seam blend) it is an exact copy.
    const Sequence in = tagged_sequence({4, 4, 16}, 40);
    BakeOptions o = staggered_options(12, 8, 4, FlowLine{{{2, 2, 1}, {2, 2, 15}}});
    o.overlap = Overlap::smooth;
    o.fill = Fill::blend;
    o.schedule.seam_blend = 3;
    const BakePlan plan(in.grid, o);
    const Sequence out = bake_sequence(in, o);
    ASSERT_EQ(out.frame_count(), 12);
    for (int t = 0; t < 12; ++t)
        for (std::size_t v = 0; v < in.grid.voxel_count(); ++v) {
            FrameWeight parts[2];
            const int n = plan.schedule().phase_recipe(plan.voxel_phases()[v], t, parts);
            glm::vec3 expect(0.0f);
            for (int i = 0; i < n; ++i) expect += parts[i].weight * in.frames[std::size_t(parts[i].frame)][v];
            if (n == 1) ASSERT_EQ(out.frames[t][v], in.frames[std::size_t(parts[0].frame)][v]);
            else ASSERT_EQ(out.frames[t][v], expect);
            // The frame read is start + t modulo K.
            ASSERT_EQ((parts[0].frame - t) % 12, 0);
        }
}

TEST(Bake, KeepVarianceRestoresTheEnergyOfBlendedNoise) {
    // Independent noise frames: a plain 50/50 blend halves the fluctuation's energy, keep_variance does not.
    Sequence in;
    in.grid.dims = {16, 16, 16};
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int f = 0; f < 24; ++f) {
        Frame frame(in.grid.voxel_count());
        for (glm::vec3& v : frame) v = glm::vec3(noise(rng), noise(rng), noise(rng));
        in.frames.push_back(frame);
    }
    // One block: every voxel has phase 0 and blends frames t and t + K over the whole loop.
    BakeOptions o = staggered_options(12, 1, 16, FlowLine{{{8, 8, 0}, {8, 8, 16}}});
    o.overlap = Overlap::smooth;
    o.fill = Fill::blend;
    o.schedule.seam_blend = 12;
    auto energy_at = [&](bool keep, int t) {
        o.keep_variance = keep;
        const Sequence out = bake_sequence(in, o);
        double e = 0.0;
        for (const glm::vec3& v : out.frames[std::size_t(t)]) e += double(glm::dot(v, v));
        return e / double(in.grid.voxel_count());
    };
    EXPECT_NEAR(energy_at(false, 6), 1.5, 0.1);  // 3 components x (0.5^2 + 0.5^2)
    EXPECT_NEAR(energy_at(true, 6), 3.0, 0.2);
}

TEST(Bake, FitStepSpreadsTheStaircaseOverTheFramesTheInputHas) {
    BakeOptions o = staggered_options(60, 50, 16, FlowLine{{{0, 0, 0}, {0, 0, 1}}});
    o.schedule.step = ScheduleOptions::fit_step;
    o.schedule.seam_blend = ScheduleOptions::default_seam_blend;  // 40 for K = 60
    EXPECT_DOUBLE_EQ(fit_to_input(o, 109).schedule.step, 9.0 / 49.0);   // 109 - 60 - 40 spare frames
    EXPECT_DOUBLE_EQ(fit_to_input(o, 500).schedule.step, 1.0);          // never more than a frame per block
    EXPECT_ERROR_WITH(fit_to_input(o, 99), "the input has 99 frames; from start 0 a loop of K = 60 with a seam "
                                           "blend of 40 needs at least 100");
    o.schedule.seam_blend = 0;
    EXPECT_DOUBLE_EQ(fit_to_input(o, 109).schedule.step, 1.0);  // the paper's staircase exactly
    EXPECT_ERROR_WITH(fit_to_input(o, 0), "needs the input's frame count");
    Grid g;
    g.dims = {4, 4, 40};
    o.flowline = FlowLine{{{2, 2, 0}, {2, 2, 40}}};
    EXPECT_EQ(BakePlan(g, o, 80).required_frames(), 80);  // the fitted plan uses every frame
}

TEST(Bake, MinimumInputFramesIsWhatTheHungriestScheduleReads) {
    BakeOptions fitted;  // the default: K = 24 and a seam blend of 16, fitted to what the input has
    fitted.schedule.loop = 24;
    fitted.blocks = 16;
    EXPECT_EQ(minimum_input_frames(fitted), 24 + 16);
    EXPECT_NO_THROW(fit_to_input(fitted, 40));
    EXPECT_ERROR_WITH(fit_to_input(fitted, 39), "needs at least 40");
    BakeOptions paper = BakeOptions::paper();
    paper.schedule.loop = 24;
    paper.blocks = 16;
    paper.schedule.start = 3;
    EXPECT_EQ(minimum_input_frames(paper), 3 + 24 + 16 - 1);  // one frame of phase per block
    BakeOptions crossfade;
    crossfade.schedule.kind = ScheduleKind::crossfade;
    crossfade.schedule.loop = 24;
    crossfade.schedule.blend = 6;
    EXPECT_EQ(minimum_input_frames(crossfade), 30);
}

// Phases past K (many blocks, a short loop): a smooth-phase voxel may read K, 2K, ... frames on;
// every voxel is its own recipe's weighted sum, exactly.
TEST(Bake, SmoothPhasesBeyondTheLoopLengthReadTheirOwnFrames) {
    const Sequence in = tagged_sequence({3, 3, 24}, 40);
    BakeOptions o = staggered_options(4, 20, 3, FlowLine{{{1.5, 1.5, 0.5}, {1.5, 1.5, 23.5}}});
    o.overlap = Overlap::smooth;
    o.fill = Fill::blend;
    o.schedule.seam_blend = 2;
    o.schedule.step = 1.0;  // phases 0..19, five loop lengths
    const BakePlan plan(in.grid, o, in.frame_count());
    ASSERT_GT(plan.required_frames(), 19 + 4);
    const Sequence out = bake_sequence(in, o);
    const std::vector<float>& phase = plan.voxel_phases();
    EXPECT_GT(*std::max_element(phase.begin(), phase.end()), 12.0f);
    for (int t = 0; t < 4; ++t)
        for (std::size_t v = 0; v < in.grid.voxel_count(); ++v) {
            FrameWeight parts[2];
            const int count = plan.schedule().phase_recipe(double(phase[v]), t, parts);
            glm::vec3 expected(0.0f);
            for (int p = 0; p < count; ++p) expected += parts[p].weight * in.frames[std::size_t(parts[p].frame)][v];
            ASSERT_EQ(out.frames[std::size_t(t)][v], expected) << "t " << t << " voxel " << v;
        }
}
