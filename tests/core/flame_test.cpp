// The flame a loop drives: transport, picture, and the measures of what the eye sees.
#include <cmath>

#include <gtest/gtest.h>

#include "loopfield/flame.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A 16 x 12 x 32 box of voxel size 0.05, 24 fps.
Grid box() {
    Grid g;
    g.dims = {16, 12, 32};
    g.voxel_size = 0.05;
    return g;
}

// Upward flow whose horizontal part turns smoothly with time: frame f leans at angle
// 2 pi f / `turn` frames, with a swirl so the flame has structure to move.
Sequence turning_flow(int frames, double turn) {
    Sequence s;
    s.grid = box();
    s.fps = 24.0;
    for (int f = 0; f < frames; ++f) {
        const double a = 2.0 * kPi * f / turn;
        Frame frame(s.grid.voxel_count());
        for (int z = 0; z < s.grid.dims.z; ++z)
            for (int y = 0; y < s.grid.dims.y; ++y)
                for (int x = 0; x < s.grid.dims.x; ++x) {
                    const double sx = std::sin(2.0 * kPi * (z / 16.0 + f / 30.0)), sy = std::cos(2.0 * kPi * (x / 12.0));
                    frame[s.grid.index(x, y, z)] = glm::vec3(float(0.5 * std::cos(a) + 0.2 * sx),
                                                            float(0.5 * std::sin(a) + 0.2 * sy), 1.2f);
                }
        s.frames.push_back(std::move(frame));
    }
    return s;
}

FlameOptions options_for(const Grid& g) {
    FlameOptions o;
    o.emitter.centre = {0.5 * g.dims.x * g.voxel_size, 0.5 * g.dims.y * g.voxel_size, 3 * g.voxel_size};
    o.emitter.radius = 3 * g.voxel_size;
    o.min_height = 64;
    o.threads = 1;
    return o;
}

// The first `count` frames of a sequence, as a loop of their own: what the simple schedule bakes.
Sequence first_frames(const Sequence& s, int count) {
    Sequence out;
    out.grid = s.grid;
    out.fps = s.fps;
    out.frames.assign(s.frames.begin(), s.frames.begin() + count);
    return out;
}

TEST(Flame, SameOptionsGiveTheSameBytesOnAnyThreadCount) {
    const Sequence flow = turning_flow(20, 40.0);
    std::vector<std::vector<float>> pictures;
    for (int threads : {1, 3}) {
        SequenceSource source(flow);
        FlameOptions o = options_for(flow.grid);
        o.threads = threads;
        const FlameRenderer renderer(flow.grid, o);
        Flame flame(source, true, o);
        for (int t = 0; t < 30; ++t) flame.advance();
        FlameImage image;
        renderer.render(flame, image);
        pictures.push_back(image.rgb);
        EXPECT_EQ(flame.frame(), 30);
    }
    EXPECT_EQ(pictures[0], pictures[1]);
}

TEST(Flame, HeatRisesWithTheFlowCoolsAndNeverGoesNegative) {
    const Sequence flow = turning_flow(8, 1e9);  // a steady lean
    SequenceSource source(flow);
    FlameOptions o = options_for(flow.grid);
    Flame flame(source, true, o);
    for (int t = 0; t < 24; ++t) flame.advance();
    const std::vector<float>& temperature = flame.temperature();
    const Grid& g = flow.grid;
    double low = 0.0, high = 0.0;
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const float t = temperature[g.index(x, y, z)];
                EXPECT_GE(t, 0.0f);
                EXPECT_LE(t, float(o.temperature));
                (z < 10 ? low : high) += t;
            }
    EXPECT_GT(high, 0.0) << "heat carried up the column";
    // Faster cooling keeps the emission lower.
    const FlameRenderer renderer(g, o);
    const double height = renderer.emission_height(flame);
    FlameOptions cold = o;
    cold.cooling = 4.0 * o.cooling;
    SequenceSource again(flow);
    Flame quick(again, true, cold);
    for (int t = 0; t < 24; ++t) quick.advance();
    EXPECT_LT(FlameRenderer(g, cold).emission_height(quick), height);
}

TEST(Flame, EveryValueOutsideTheActiveBoxIsZero) {
    const Sequence flow = turning_flow(12, 40.0);
    SequenceSource source(flow);
    Flame flame(source, true, options_for(flow.grid));
    const Grid& g = flow.grid;
    for (int t = 0; t < 30; ++t) {
        flame.advance();
        const auto [lo, hi] = flame.active_box();
        ASSERT_TRUE(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z);
        std::size_t outside = 0;
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const bool in = x >= lo.x && y >= lo.y && z >= lo.z && x < hi.x && y < hi.y && z < hi.z;
                    const std::size_t i = g.index(x, y, z);
                    if (!in && (flame.temperature()[i] != 0.0f || flame.smoke()[i] != 0.0f)) ++outside;
                }
        ASSERT_EQ(outside, 0u) << "frame " << flame.frame();
    }
    EXPECT_GT(flame.active_box().second.z, 20) << "the smoke has risen";
}

TEST(Flame, AnInputPlayedOnceEndsAtItsLastFrame) {
    const Sequence flow = turning_flow(5, 40.0);
    SequenceSource source(flow);
    Flame flame(source, false, options_for(flow.grid));
    for (int t = 0; t < 4; ++t) {
        EXPECT_TRUE(flame.can_advance());
        flame.advance();
    }
    EXPECT_FALSE(flame.can_advance());
    EXPECT_ERROR_WITH(flame.advance(), "frame 4 is its last");
}

TEST(Flame, RefusesBadOptionsNamingThem) {
    const Sequence flow = turning_flow(4, 40.0);
    SequenceSource source(flow);
    FlameOptions o = options_for(flow.grid);
    o.emitter.radius = 0.0;
    EXPECT_ERROR_WITH(Flame(source, true, o), "the emitter's radius is 0");
    o = options_for(flow.grid);
    o.emitter.centre = {100.0, 100.0, 100.0};
    EXPECT_ERROR_WITH(Flame(source, true, o), "holds no voxel centre");
    o = options_for(flow.grid);
    o.cooling = std::nan("");
    EXPECT_ERROR_WITH(Flame(source, true, o), "cooling is nan");
    o = options_for(flow.grid);
    o.axis = 3;
    EXPECT_ERROR_WITH(FlameRenderer(flow.grid, o), "axis is 3");
    Sequence bad = turning_flow(3, 40.0);
    bad.frames[1][7].y = std::nanf("");
    SequenceSource bad_source(bad);
    Flame flame(bad_source, true, options_for(bad.grid));
    EXPECT_ERROR_WITH(flame.advance(), "velocity frame 1 holds a value that is not finite");
}

TEST(Flame, PictureIsAtLeastTheHeightAskedInWholePixelsPerVoxel) {
    const Sequence flow = turning_flow(4, 40.0);
    for (int axis : {0, 1, 2}) {
        FlameOptions o = options_for(flow.grid);
        o.axis = axis;
        o.min_height = 100;
        const FlameRenderer r(flow.grid, o);
        const int up = axis == 2 ? flow.grid.dims.y : flow.grid.dims.z;
        const int across = axis == 0 ? flow.grid.dims.y : flow.grid.dims.x;
        EXPECT_GE(r.height(), 100);
        EXPECT_EQ(r.height(), up * r.scale());
        EXPECT_EQ(r.width(), across * r.scale());
        SequenceSource source(flow);
        Flame flame(source, true, o);
        flame.advance();
        FlameImage image;
        r.render(flame, image);
        ASSERT_EQ(image.rgb.size(), std::size_t(r.width()) * std::size_t(r.height()) * 3);
        for (float v : image.rgb) ASSERT_TRUE(v >= 0.0f && v <= 1.0f) << v;
        EXPECT_GT(image.brightness(), 0.0);
    }
}

TEST(Flame, BlackbodyRampGlowsRedThenBurnsTowardsWhite) {
    FlameOptions o = options_for(box());
    const FlameRenderer r(box(), o);
    const std::array<float, 3> dim = r.display_colour(0.5, 1.0), hot = r.display_colour(1.0, 1.0),
                               white = r.display_colour(1.0, 100.0);
    EXPECT_GT(dim[0], dim[1]);
    EXPECT_GT(dim[1], dim[2]);
    EXPECT_GT(hot[1], dim[1]);
    EXPECT_GT(white[2], 0.99f);
    EXPECT_LT(r.display_colour(0.0, 1.0)[0], 0.5f / 255.0f) << "ambient air does not glow";
}

// The paper's comparison in miniature: the simple loop (the first K frames, wrapped) turns the
// flow at once at the loop point, and the flame's picture kinks there; the input itself moves
// smoothly. The worst frame is the loop point.
TEST(Flame, SimpleLoopKinksAtTheLoopPointAndTheInputDoesNot) {
    const int K = 24;
    const Sequence flow = turning_flow(3 * K, 2.0 * K);  // the lean turns by half a circle in K frames
    const FlameOptions o = options_for(flow.grid);
    SequenceSource input(flow);
    const FlameRecord reference = record_flame(input, false, o, {K, 2 * K}, K);
    EXPECT_EQ(reference.frames(), 2 * K);
    const Sequence simple = first_frames(flow, K);
    SequenceSource loop(simple);
    const FlameRecord looped = record_flame(loop, true, o, {K, 3 * K}, K);
    ASSERT_EQ(looped.frames(), 3 * K);
    ASSERT_EQ(int(looped.jerk().size()), 3 * K - 2);

    const FlameMetrics own = measure_flame(reference, reference);
    const FlameMetrics m = measure_flame(looped, reference);
    EXPECT_GT(m.flame_jerk_prominence, 3.0 * own.flame_jerk_prominence)
        << "simple " << m.flame_jerk_prominence << ", input " << own.flame_jerk_prominence;
    // Recording starts at time K, so loop points are recorded frames K and 2K; the velocity jumps in
    // the step into them, which the second difference sees centred on that frame or the one before.
    const int worst = m.flame_worst_frame;
    EXPECT_TRUE(worst == K - 1 || worst == K || worst == 2 * K - 1 || worst == 2 * K) << worst;
    // A loop is periodic: the flame settles into the same brightness each period.
    EXPECT_NEAR(m.flame_brightness_drift, 1.0, 0.05);
    EXPECT_NEAR(m.flame_height_drift, 1.0, 0.05);
    EXPECT_EQ(own.flame_jerk_median, 1.0);
}

TEST(Flame, MeasuresNeedAMovingReference) {
    const Sequence still = turning_flow(6, 1e9);
    Sequence frozen = still;
    for (Frame& f : frozen.frames)
        for (glm::vec3& v : f) v = glm::vec3(0.0f);
    SequenceSource source(frozen);
    const FlameOptions o = options_for(frozen.grid);
    const FlameRecord r = record_flame(source, false, o, {2, 4}, 2);
    EXPECT_ERROR_WITH(measure_flame(r, r), "does not change from frame to frame");
    FlameRecord tiny(2);
    EXPECT_ERROR_WITH(measure_flame(tiny, r), "the measures need at least 3");
    EXPECT_ERROR_WITH(FlameRecord(0), "period is 0");
}

TEST(Flame, DefaultEmitterSitsAtTheFlowLinesFirstPoint) {
    const Sequence flow = turning_flow(6, 1e9);
    SequenceSource source(flow);
    const FlameEmitter e = default_flame_emitter(source);
    EXPECT_GT(e.radius, 0.0);
    EXPECT_LT(e.centre.z, 0.5 * flow.grid.dims.z * flow.grid.voxel_size) << "the line starts low";
    EXPECT_NO_THROW(e.validate());
}

}  // namespace
}  // namespace loopfield
