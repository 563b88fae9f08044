// Scalar channels through the bake: the velocity's recipes voxel by voxel, signs kept, errors named.
#include <algorithm>
#include <random>

#include "loopfield/channels.hpp"
#include "test_util.hpp"

using namespace loopfield;

namespace {

// Noise frames whose x component is the given sign's magnitude or signed.
Sequence noise_sequence(glm::ivec3 dims, int frames, bool nonnegative_x, unsigned seed) {
    Sequence s;
    s.grid.dims = dims;
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int f = 0; f < frames; ++f) {
        Frame frame(s.grid.voxel_count());
        for (glm::vec3& v : frame) {
            v = glm::vec3(noise(rng), noise(rng), noise(rng));
            if (nonnegative_x) v.x = std::abs(v.x);
        }
        s.frames.push_back(frame);
    }
    return s;
}

std::vector<ScalarFrame> x_components(const Sequence& s) {
    std::vector<ScalarFrame> out;
    for (const Frame& f : s.frames) {
        ScalarFrame x(f.size());
        for (std::size_t v = 0; v < f.size(); ++v) x[v] = f[v].x;
        out.push_back(x);
    }
    return out;
}

// The default staggered loop (smooth overlap, blend fill, seam blend, keep variance) on a 12^3 box.
BakeOptions default_options() {
    BakeOptions o;
    o.schedule.kind = ScheduleKind::staggered;
    o.schedule.loop = 8;
    o.schedule.seam_blend = 4;
    o.blocks = 4;
    o.block_size = 6;
    o.flowline = FlowLine{{{6, 6, 1}, {6, 6, 11}}};
    return o;
}

struct Baked {
    std::vector<Frame> velocity;
    std::vector<std::vector<ScalarFrame>> scalars;  // [channel][t]
};

Baked bake_all(const Sequence& in, std::vector<ScalarSource*> scalars, const BakeOptions& o) {
    SequenceSource source(in);
    const BakePlan plan(in.grid, fit_to_input(o, in.frame_count()), in.frame_count());
    Baked b;
    b.scalars.resize(scalars.size());
    bake(source, scalars, plan, [&](int, const Frame& v, const std::vector<const ScalarFrame*>& s) {
        b.velocity.push_back(v);
        for (std::size_t c = 0; c < s.size(); ++c) b.scalars[c].push_back(*s[c]);
    });
    return b;
}

}  // namespace

TEST(Channels, AScalarIsBlendedByTheVelocitysRecipes) {
    // A channel equal to the velocity's x component stays equal to it, bit for bit, whatever its
    // sign: without keeping the variance every blend is a convex weighted sum; keeping it, only a
    // voxel whose inputs all happen to be >= 0 may differ, and then only by being held at 0.
    const Sequence in = noise_sequence({12, 12, 12}, 30, false, 1);
    for (const bool keep : {false, true}) {
        BakeOptions o = default_options();
        o.keep_variance = keep;
        ScalarFramesSource vx("vx", in.grid, x_components(in));
        const Baked b = bake_all(in, {&vx}, o);
        ASSERT_EQ(b.velocity.size(), 8u);
        std::size_t held = 0;
        for (std::size_t t = 0; t < b.velocity.size(); ++t)
            for (std::size_t v = 0; v < in.grid.voxel_count(); ++v) {
                const float s = b.scalars[0][t][v], x = b.velocity[t][v].x;
                held += s != x;
                if (s != x) ASSERT_TRUE(keep && s == 0.0f && x < 0.0f) << "keep " << keep << " t " << t << " voxel " << v;
            }
        EXPECT_LT(held, in.grid.voxel_count() / 100) << "keep " << keep;
    }
}

TEST(Channels, KeepingTheVarianceNeverTakesANonNegativeChannelBelowZero) {
    // Inputs >= 0: the velocity's x (same values, no clamp) dips below zero where the variance is
    // kept; the scalar is exactly max(that, 0).
    const Sequence in = noise_sequence({12, 12, 12}, 30, true, 2);
    ScalarFramesSource density("density", in.grid, x_components(in));
    const Baked b = bake_all(in, {&density}, default_options());
    std::size_t clamped = 0;
    for (std::size_t t = 0; t < b.velocity.size(); ++t)
        for (std::size_t v = 0; v < in.grid.voxel_count(); ++v) {
            const float vx = b.velocity[t][v].x, d = b.scalars[0][t][v];
            ASSERT_EQ(d, std::max(vx, 0.0f)) << "t " << t << " voxel " << v;
            clamped += vx < 0.0f;
        }
    EXPECT_GT(clamped, 0u) << "the test's blends should have crossed zero somewhere";
}

TEST(Channels, ChannelsArriveInTheOrderGivenWithTheirOwnValues) {
    const Sequence in = noise_sequence({12, 12, 12}, 30, false, 3);
    std::vector<ScalarFrame> zeros(std::size_t(in.frame_count()), ScalarFrame(in.grid.voxel_count(), 0.0f));
    std::vector<ScalarFrame> ones(std::size_t(in.frame_count()), ScalarFrame(in.grid.voxel_count(), 1.0f));
    ScalarFramesSource a("zero", in.grid, zeros), c("one", in.grid, ones);
    const Baked b = bake_all(in, {&a, &c}, default_options());
    for (std::size_t t = 0; t < b.velocity.size(); ++t) {
        EXPECT_EQ(*std::max_element(b.scalars[0][t].begin(), b.scalars[0][t].end()), 0.0f);
        for (float x : b.scalars[1][t]) ASSERT_NEAR(x, 1.0f, 1e-6f) << "a constant stays constant";
    }
}

TEST(Channels, RefusesAChannelThatDoesNotMatchNamingIt) {
    const Sequence in = noise_sequence({12, 12, 12}, 30, false, 4);
    SequenceSource source(in);
    const BakeOptions o = fit_to_input(default_options(), in.frame_count());
    const BakePlan plan(in.grid, o, in.frame_count());
    const auto sink = [](int, const Frame&, const std::vector<const ScalarFrame*>&) {};

    Grid other = in.grid;
    other.dims.x = 11;
    ScalarFramesSource wrong_grid("density", other, std::vector<ScalarFrame>(30, ScalarFrame(other.voxel_count())));
    EXPECT_ERROR_WITH(bake(source, {&wrong_grid}, plan, sink), "channel density grid (11 x 12 x 12 voxels");

    ScalarFramesSource short_channel("flame", in.grid, std::vector<ScalarFrame>(9, ScalarFrame(in.grid.voxel_count())));
    EXPECT_ERROR_WITH(bake(source, {&short_channel}, plan, sink), "the channel flame has 9");

    std::vector<ScalarFrame> frames = x_components(in);
    frames[std::size_t(o.schedule.start)][in.grid.index(2, 3, 4)] = std::numeric_limits<float>::quiet_NaN();
    ScalarFramesSource nan_channel("temperature", in.grid, frames);
    EXPECT_ERROR_WITH(bake(source, {&nan_channel}, plan, sink),
                      "temperature frame " + std::to_string(o.schedule.start) + ": voxel (2, 3, 4) is nan");

    EXPECT_ERROR_WITH(bake(source, {nullptr}, plan, sink), "a scalar channel is null");
    EXPECT_ERROR_WITH(ScalarFramesSource("density", in.grid, {}), "channel density: no frames");
}
