// The Sampler's cache: every budget gives DESIGN.md's values, whatever row layout it picks
// (whole groups in blocks of rows, the loop's seam sharing a block, frames in rows modulo the
// row count, frame K - 1 moved off frame 0's row, K = 1), through forward play, random
// times and whole-frame decodes; and playing forward decodes each unit once per group.
#include <random>

#include <gtest/gtest.h>

#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/encoder.hpp"
#include "synthetic_fields.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

struct Case {
    const char* name;
    int frames, group;   // K and frames per group
    int cached_frames;   // the budget, in whole frames
};

// 13 x 9 x 6 voxels in bricks of 4: bricks clipped at the far faces, stencils straddling bricks.
Grid case_grid() { return test::small_grid(13, 9, 6, 0.25, {1.0, -2.0, 0.5}); }

std::shared_ptr<const Field> raw_field(const Grid& g, const std::vector<Frame>& frames, int group) {
    EncodeOptions o;
    o.codec = Codec::raw;
    o.brick = 4;
    o.frames_per_group = group;
    return encode_field(g, 24.0, frames, o);
}

SamplerOptions budget(const Grid& g, int frames) {
    SamplerOptions so;
    so.cache_bytes = std::size_t(frames) * g.voxel_count() * 3 * sizeof(float);
    return so;
}

/// Points over the whole domain and a little beyond it, many on brick faces.
std::vector<float> points(const Grid& g, std::size_t count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-0.1, 1.1);
    std::vector<float> xyz(3 * count);
    for (std::size_t i = 0; i < count; ++i)
        for (int a = 0; a < 3; ++a) {
            double c = u(rng) * g.dims[a];
            if (i % 4 == 0) c = 4.0 * std::floor(c / 4.0) + 0.3;  // between voxels 3 and 4 of a brick pair
            xyz[3 * i + std::size_t(a)] = float(g.origin[a] + c * g.voxel_size);
        }
    return xyz;
}

void expect_dense(Sampler& s, const Grid& g, const std::vector<Frame>& frames, double t, const std::vector<float>& xyz,
                  const std::string& where) {
    std::vector<float> out(xyz.size());
    const std::size_t n = xyz.size() / 3;
    s.sample_batch(t, xyz.data(), n, out.data());
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3 p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
        const glm::dvec3 ref = test::dense_sample(g, frames, t, p, false);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(out[3 * i + std::size_t(c)], ref[c], 2e-5) << where << " t " << t << " point " << i;
    }
}

class SamplerCache : public ::testing::TestWithParam<Case> {};

TEST_P(SamplerCache, ForwardPlayRandomTimesAndFramesMatchTheDenseLoop) {
    const Case c = GetParam();
    const Grid g = case_grid();
    const auto frames = synthetic::turbulent(g, c.frames);
    const auto field = raw_field(g, frames, c.group);
    Sampler s(field, budget(g, c.cached_frames));
    const std::vector<float> xyz = points(g, 300, 9);
    // Forward over three loops in half frames, through the seam K - 1 -> 0 each time.
    for (int step = 0; step < 6 * c.frames; ++step) expect_dense(s, g, frames, 0.5 * step + 0.25, xyz, c.name);
    // Times in any order, backwards included.
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> ut(-2.0 * c.frames, 3.0 * c.frames);
    for (int i = 0; i < 40; ++i) expect_dense(s, g, frames, ut(rng), xyz, c.name);
    // Whole frames through the same cache, between samples.
    std::vector<float> a(g.voxel_count() * 3), b(a.size());
    for (int k = c.frames - 1; k >= 0; --k) {
        field->decode_frame(k, a.data());
        s.decode_frame(k, b.data());
        ASSERT_EQ(a, b) << c.name << " frame " << k;
        expect_dense(s, g, frames, k + 0.5, xyz, c.name);
    }
}

INSTANTIATE_TEST_SUITE_P(
    Layouts, SamplerCache,
    ::testing::Values(Case{"two_blocks", 12, 3, 6},            // 4 groups in 2 blocks
                      Case{"two_blocks_odd_seam", 7, 3, 6},    // 3 groups: the last shares group 0's block
                      Case{"three_blocks_moved_seam", 10, 3, 9},  // 4 groups: the last moves to block 1
                      Case{"every_group", 8, 3, 100},          // the whole loop fits
                      Case{"modulo_rows", 12, 4, 5},           // fewer rows than two groups
                      Case{"modulo_seam", 7, 4, 3},            // K - 1 would share frame 0's row
                      Case{"minimum_odd_loop", 5, 2, 0},       // 2 rows would put K - 1 on frame 0's row
                      Case{"minimum_odd_loop_3_rows", 9, 2, 0},  // the same, and 3 rows keep K - 1 apart
                      Case{"minimum", 6, 3, 0},                // 2 rows
                      Case{"one_group", 5, 8, 2},              // K below the group size
                      Case{"one_frame", 1, 8, 0}),             // K = 1
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

TEST(SamplerCacheCost, PlayingForwardDecodesEachUnitOncePerGroup) {
    const Grid g = case_grid();
    const int K = 12, group = 3;
    const auto field = raw_field(g, synthetic::smooth(g, K), group);
    const std::vector<float> xyz = points(g, 2000, 4);  // touches every brick
    std::vector<float> out(xyz.size());
    auto play_loop = [&](Sampler& s, int loop) {
        for (int step = 0; step < 2 * K; ++step) s.sample_batch(K * loop + 0.5 * step, xyz.data(), xyz.size() / 3, out.data());
    };
    Sampler blocks(field, budget(g, 2 * group));  // two groups: one loop decodes every unit once
    play_loop(blocks, 0);
    const std::uint64_t first = blocks.unit_decodes();
    play_loop(blocks, 1);
    EXPECT_EQ(first, field->unit_count() + field->unit_count() / std::size_t(field->group_count()));  // + group 0 at the seam
    EXPECT_EQ(blocks.unit_decodes() - first, field->unit_count());
    EXPECT_EQ(blocks.cache_capacity_units(), std::size_t(2 * group) * (field->unit_count() / std::size_t(field->group_count())));
    EXPECT_EQ(blocks.cache_bytes(), std::size_t(2 * group) * g.voxel_count() * 3 * sizeof(float));

    Sampler whole(field, budget(g, K));  // the whole loop: nothing is decoded twice
    play_loop(whole, 0);
    play_loop(whole, 1);
    EXPECT_EQ(whole.unit_decodes(), field->unit_count());
}

}  // namespace
}  // namespace loopfield
