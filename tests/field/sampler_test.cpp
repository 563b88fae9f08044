// Sampling: DESIGN.md's conventions exactly, on raw fields (exact) and lossy ones (within the bound).
#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/encoder.hpp"
#include "synthetic_fields.hpp"
#include "test_util.hpp"

namespace loopfield {
namespace {

using test::expect_error;

/// Frame k, voxel (x, y, z) = (x + 10 y + 100 z + 1000 k, -x, 2 k): trilinear and time-linear
/// values are then easy to compute by hand.
std::vector<Frame> ramp_frames(const Grid& g, int K) {
    std::vector<Frame> frames(std::size_t(K), Frame(g.voxel_count()));
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x)
                    frames[std::size_t(k)][g.index(x, y, z)] =
                        glm::vec3(float(x + 10 * y + 100 * z + 1000 * k), float(-x), float(2 * k));
    return frames;
}

std::shared_ptr<const Field> raw_field(const Grid& g, const std::vector<Frame>& frames, int brick = 4, int group = 3) {
    EncodeOptions o;
    o.codec = Codec::raw;
    o.brick = brick;
    o.frames_per_group = group;
    return encode_field(g, 24.0, frames, o);
}

TEST(Sampler, ExactAtVoxelCentresAndFrameTimes) {
    const Grid g = test::small_grid(9, 6, 5);
    const auto frames = ramp_frames(g, 7);
    Sampler s(raw_field(g, frames));
    for (int k = 0; k < 7; ++k)
        for (int z = 0; z < 5; ++z)
            for (int y = 0; y < 6; ++y)
                for (int x = 0; x < 9; ++x) {
                    const glm::vec3 v = s.sample(double(k), g.voxel_center(x, y, z));
                    ASSERT_EQ(v, frames[std::size_t(k)][g.index(x, y, z)]) << k << " " << x << " " << y << " " << z;
                }
}

TEST(Sampler, HandComputedTrilinearAndTimeLinear) {
    const Grid g = test::small_grid(9, 6, 5);
    Sampler s(raw_field(g, ramp_frames(g, 7)));
    // Between voxels (2,1,3) and (3,2,4): u = (2.25, 1.5, 3.75), at t = 4.5 (frames 4 and 5).
    const glm::dvec3 p = g.origin + (glm::dvec3(2.25, 1.5, 3.75) + 0.5) * g.voxel_size;
    const glm::vec3 v = s.sample(4.5, p);
    EXPECT_NEAR(v.x, 2.25 + 10 * 1.5 + 100 * 3.75 + 1000 * 4.5, 1e-3);
    EXPECT_NEAR(v.y, -2.25, 1e-5);
    EXPECT_NEAR(v.z, 9.0, 1e-5);
    // From the last frame to the first: t = 6.25 blends frame 6 (0.75) and frame 0 (0.25).
    const glm::vec3 w = s.sample(6.25, g.voxel_center(1, 1, 1));
    EXPECT_NEAR(w.x, 111 + 1000 * (0.75 * 6 + 0.25 * 0), 1e-3);
    EXPECT_NEAR(w.z, 0.75 * 12 + 0.25 * 0, 1e-5);
}

TEST(Sampler, PeriodicInTime) {
    const Grid g = test::small_grid(8, 8, 8);
    const auto frames = synthetic::turbulent(g, 6);
    Sampler s(raw_field(g, frames));
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> pos(-1.0, 5.0), time(-20.0, 20.0);
    for (int i = 0; i < 200; ++i) {
        const glm::dvec3 p(pos(rng), pos(rng) + 2.0, pos(rng));
        const double t = std::floor(time(rng));  // integer times: t + K and t - 3K are exact
        const glm::vec3 a = s.sample(t, p), b = s.sample(t + 6.0, p), c = s.sample(t - 18.0, p);
        ASSERT_EQ(a, b);
        ASSERT_EQ(a, c);
        const double tf = time(rng);
        const glm::vec3 d = s.sample(tf, p), e = s.sample(tf + 6.0, p), f = s.sample(tf - 18.0, p);
        for (int k = 0; k < 3; ++k) {
            ASSERT_NEAR(d[k], e[k], 1e-5);
            ASSERT_NEAR(d[k], f[k], 1e-5);
        }
    }
    // Huge and negative times, and a time just below a multiple of K.
    EXPECT_EQ(s.sample(6e12, g.voxel_center(2, 3, 4)), s.sample(0.0, g.voxel_center(2, 3, 4)));
    const glm::vec3 below = s.sample(-1e-18, g.voxel_center(2, 3, 4));
    EXPECT_EQ(below, s.sample(0.0, g.voxel_center(2, 3, 4)));
    EXPECT_TRUE(std::isfinite(s.sample(-1e300, g.voxel_center(1, 1, 1)).x));
}

TEST(Sampler, MatchesDenseTrilinearAcrossBricks) {
    // 19 x 9 x 6 with bricks of 4: bricks straddle the far faces; many stencils straddle bricks.
    const Grid g = test::small_grid(19, 9, 6, 0.25, {3.0, -2.0, 1.0});
    const auto frames = synthetic::turbulent(g, 5);
    for (Border border : {Border::clamp, Border::zero}) {
        SamplerOptions so;
        so.border = border;
        Sampler s(raw_field(g, frames), so);
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> ux(-2.0, 21.0), uy(-2.0, 11.0), uz(-2.0, 8.0), ut(-7.0, 12.0);
        for (int i = 0; i < 4000; ++i) {
            const glm::dvec3 p = g.origin + glm::dvec3(ux(rng), uy(rng), uz(rng)) * g.voxel_size;
            const double t = ut(rng);
            const glm::dvec3 ref = test::dense_sample(g, frames, t, p, border == Border::zero);
            const glm::vec3 v = s.sample(t, p);
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(v[k], ref[k], 1e-5) << i;
        }
    }
}

TEST(Sampler, LossyWithinTheRecordedError) {
    const Grid g = test::small_grid(21, 14, 10);
    const auto frames = synthetic::plume(g, 9);
    EncodeOptions o;
    o.tolerance = 0.01;
    o.brick = 8;
    o.frames_per_group = 4;
    const auto field = encode_field(g, 24.0, frames, o);
    Sampler s(field);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 22.0), t(0.0, 9.0);
    const double bound = field->max_rel_error() * field->max_speed() * (1 + 1e-5) + 1e-6;
    for (int i = 0; i < 3000; ++i) {
        const glm::dvec3 p = g.origin + glm::dvec3(u(rng), u(rng) * 14 / 22, u(rng) * 10 / 22) * g.voxel_size;
        const double ti = t(rng);
        const glm::dvec3 d = glm::dvec3(s.sample(ti, p)) - test::dense_sample(g, frames, ti, p, false);
        ASSERT_LE(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), bound);
    }
}

TEST(Sampler, BorderModes) {
    const Grid g = test::small_grid(4, 3, 2);
    const auto frames = ramp_frames(g, 2);
    const auto field = raw_field(g, frames);
    Sampler clamp(field);
    SamplerOptions zo;
    zo.border = Border::zero;
    Sampler zero(field, zo);
    const glm::dvec3 far_outside = g.origin + glm::dvec3(100.0, -50.0, 0.75);
    // Clamp: the border voxel (3, 0, 0/1 blended at u.z = 0.5 - 0.5 = ... clamped per axis).
    const glm::vec3 c = clamp.sample(0.0, far_outside);
    EXPECT_EQ(c, clamp.sample(0.0, glm::dvec3(g.voxel_center(3, 0, 0).x, g.voxel_center(3, 0, 0).y, far_outside.z)));
    EXPECT_EQ(zero.sample(0.0, far_outside), glm::vec3(0.0f));
    // Inside the domain box (even in the half-voxel margin) the modes agree.
    const glm::dvec3 margin = g.origin + glm::dvec3(0.1, 0.2, 0.05) * g.voxel_size;
    EXPECT_EQ(zero.sample(0.5, margin), clamp.sample(0.5, margin));
    EXPECT_EQ(clamp.sample(0.5, margin), clamp.sample(0.5, g.voxel_center(0, 0, 0)));
    EXPECT_EQ(clamp.border(), Border::clamp);
}

TEST(Sampler, SizeOneAxes) {
    for (glm::ivec3 dims : {glm::ivec3(1, 5, 3), glm::ivec3(6, 1, 1), glm::ivec3(1, 1, 1)}) {
        const Grid g = test::small_grid(dims.x, dims.y, dims.z);
        const auto frames = synthetic::turbulent(g, 3);
        Sampler s(raw_field(g, frames));
        std::mt19937 rng(2);
        std::uniform_real_distribution<double> u(-1.0, 7.0);
        for (int i = 0; i < 300; ++i) {
            const glm::dvec3 p = g.origin + glm::dvec3(u(rng), u(rng), u(rng)) * g.voxel_size;
            const glm::dvec3 ref = test::dense_sample(g, frames, 1.3, p, false);
            const glm::vec3 v = s.sample(1.3, p);
            for (int k = 0; k < 3; ++k) ASSERT_NEAR(v[k], ref[k], 1e-5);
        }
    }
}

TEST(Sampler, BatchEqualsSingleAndMarksNonFinitePoints) {
    const Grid g = test::small_grid(10, 7, 9);
    const auto field = raw_field(g, synthetic::smooth(g, 4));
    Sampler a(field), b(field);
    std::vector<float> xyz = {-0.5f, 2.5f, 0.5f, 1.0f, 3.0f, 2.0f, NAN, 0.0f, 0.0f, 2.2f, 4.4f, 1.1f};
    std::vector<float> out(xyz.size());
    a.sample_batch(2.7, xyz.data(), 4, out.data());
    for (int i : {0, 1, 3}) {
        const glm::vec3 v = b.sample(2.7, glm::dvec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]));
        EXPECT_EQ(v, glm::vec3(out[3 * i], out[3 * i + 1], out[3 * i + 2]));
    }
    EXPECT_TRUE(std::isnan(out[6]));
    expect_error([&] { a.sample_batch(NAN, xyz.data(), 1, out.data()); }, {"time", "nan"});
    expect_error([&] { a.sample_batch(0.0, nullptr, 1, out.data()); }, {"null"});
    EXPECT_NO_THROW(a.sample_batch(0.0, nullptr, 0, nullptr));
    expect_error([&] { a.sample(INFINITY, {0, 0, 0}); }, {"time", "inf"});
    expect_error([&] { a.sample(0.0, {0, NAN, 0}); }, {"point", "nan"});
    expect_error([] { Sampler s(nullptr); }, {"null field"});
}

TEST(Sampler, SmallCacheStillCorrect) {
    const Grid g = test::small_grid(40, 36, 20);
    const auto frames = synthetic::smooth(g, 6);
    SamplerOptions so;
    so.cache_bytes = 0;  // the minimum: 2 frames of each of the 450 bricks
    Sampler s(raw_field(g, frames), so);
    EXPECT_EQ(s.cache_capacity_units(), 900u);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> u(0.0, 40.0);
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 p = g.origin + glm::dvec3(u(rng), u(rng) * 0.9, u(rng) * 0.5) * g.voxel_size;
        const glm::dvec3 ref = test::dense_sample(g, frames, i * 0.37, p, false);
        const glm::vec3 v = s.sample(i * 0.37, p);
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(v[k], ref[k], 1e-5);
    }
    EXPECT_GT(s.unit_decodes(), 900u);
}

TEST(Sampler, DecodeFrameEqualsTheField) {
    const Grid g = test::small_grid(19, 9, 6);
    std::vector<float> a(g.voxel_count() * 3), b(a.size());
    // The smallest cache holds 3 frames per brick (2, and one more so that frames K - 1 and 0
    // differ): a group of 3 is decoded in place in it, a group of 4 through a scratch unit, with
    // frames evicted and decoded again. The default cache holds every group in place.
    for (const int frames_per_group : {3, 4}) {
        EncodeOptions o;
        o.brick = 4;
        o.frames_per_group = frames_per_group;
        const auto field = encode_field(g, 24.0, synthetic::plume(g, 7), o);
        for (const std::size_t cache_bytes : {std::size_t(0), SamplerOptions{}.cache_bytes}) {
            SamplerOptions so;
            so.cache_bytes = cache_bytes;
            Sampler s(field, so);
            for (int k : {0, 1, 2, 3, 6, 5, 0}) {
                field->decode_frame(k, a.data());
                s.decode_frame(k, b.data());
                ASSERT_EQ(a, b) << "frame " << k << ", groups of " << frames_per_group << ", cache " << cache_bytes;
            }
            expect_error([&] { s.decode_frame(7, b.data()); }, {"frame 7"});
            expect_error([&] { s.decode_frame(0, nullptr); }, {"null"});
        }
    }
}

/// Ten frames of turbulence in bricks of 8 and groups of 4 frames, the default codec.
std::shared_ptr<const Field> turbulent_field(const Grid& g) {
    EncodeOptions o;
    o.brick = 8;
    o.frames_per_group = 4;
    return encode_field(g, 24.0, synthetic::turbulent(g, 10), o);
}

TEST(Sampler, ManyThreadsOneField) {
    const Grid g = test::small_grid(24, 20, 18);
    const auto field = turbulent_field(g);
    std::vector<float> xyz(3 * 5000);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.0f, 12.0f);
    for (float& c : xyz) c = u(rng);
    std::vector<float> expected(xyz.size());
    Sampler(field).sample_batch(3.3, xyz.data(), 5000, expected.data());
    std::vector<std::vector<float>> results(4, std::vector<float>(xyz.size()));
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            Sampler s(field);
            for (int rep = 0; rep < 3; ++rep) s.sample_batch(3.3, xyz.data(), 5000, results[std::size_t(t)].data());
        });
    for (std::thread& t : threads) t.join();
    for (const auto& r : results) EXPECT_EQ(r, expected);
}

// decode_frame on the threads a Field keeps between calls: the same bytes as one thread, frame after
// frame, when the count changes, and with several callers sharing the Field (and its threads) at once.
TEST(FieldDecode, KeptThreadsGiveTheBytesOfOneThread) {
    const Grid g = test::small_grid(40, 36, 20);
    const auto field = turbulent_field(g);
    const std::size_t floats = 3 * g.voxel_count();
    std::vector<std::vector<float>> expected(10, std::vector<float>(floats));
    for (int k = 0; k < 10; ++k) field->decode_frame(k, expected[std::size_t(k)].data(), 1);
    std::vector<float> frame(floats);
    for (int threads : {2, 2, 3, 0})
        for (int k = 0; k < 10; ++k) {
            field->decode_frame(k, frame.data(), threads);
            ASSERT_EQ(frame, expected[std::size_t(k)]) << "frame " << k << ", " << threads << " threads";
        }
    std::vector<int> mismatches(3, 0);
    std::vector<std::thread> callers;
    for (int c = 0; c < 3; ++c)
        callers.emplace_back([&, c] {
            std::vector<float> mine(floats);
            for (int rep = 0; rep < 3; ++rep)
                for (int k = 0; k < 10; ++k) {
                    field->decode_frame(k, mine.data(), 2);
                    mismatches[std::size_t(c)] += mine != expected[std::size_t(k)];
                }
        });
    for (std::thread& t : callers) t.join();
    EXPECT_EQ(mismatches, std::vector<int>(3, 0));
}

// A FramePlayer keeps what later frames are predicted from: any order of frames gives
// Field::decode_frame's bytes, and playing forward holds at most three frames of details.
TEST(FramePlayer, EveryOrderGivesTheBytesOfDecodeFrame) {
    const Grid g = test::small_grid(40, 36, 20);
    EncodeOptions deep;  // groups of 8 frames: time prediction up to three frames deep; 20 frames: a short last group
    deep.brick = 8;
    deep.frames_per_group = 8;
    EncodeOptions zfp = deep;
    zfp.codec = Codec::zfp3d;
    const std::vector<Frame> frames = synthetic::turbulent(g, 20);
    for (const EncodeOptions& o : {deep, zfp}) {
        const auto field = encode_field(g, 24.0, frames, o);
        const int K = field->frame_count();
        const std::size_t floats = 3 * g.voxel_count();
        std::vector<std::vector<float>> expected(static_cast<std::size_t>(K), std::vector<float>(floats));
        for (int k = 0; k < K; ++k) field->decode_frame(k, expected[std::size_t(k)].data());
        std::vector<int> forward, backward, shuffled;
        for (int k = 0; k < 2 * K; ++k) forward.push_back(k % K);  // twice round the loop
        for (int k = K - 1; k >= 0; --k) backward.push_back(k);
        shuffled = forward;
        std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(7));
        std::vector<int> repeats = {3, 3, 1, 1, 2, 9, 8, 8, 17, 0};
        for (int threads : {1, 3}) {
            std::vector<float> frame(floats);
            for (std::vector<int>* order : {&forward, &backward, &shuffled, &repeats}) {
                FramePlayer player(field, threads);
                EXPECT_EQ(player.threads(), threads);
                std::size_t most_kept = 0, first_time_round = 0;
                for (std::size_t i = 0; i < order->size(); ++i) {
                    const int k = (*order)[i];
                    player.decode_frame(k, frame.data());
                    ASSERT_EQ(frame, expected[std::size_t(k)]) << codec_name(o.codec) << " frame " << k << ", " << threads << " threads";
                    most_kept = std::max(most_kept, player.kept_bytes());
                    if (i + 1 == std::size_t(K)) first_time_round = most_kept;
                }
                if (order != &forward) continue;
                // Three frames of details at most (each brick's store reads 4 floats past its end), and
                // the second time round reuses the first's stores.
                const std::size_t bricks = field->unit_count() / std::size_t(field->group_count());
                EXPECT_LE(most_kept, 3 * (floats + 4 * bricks) * sizeof(float)) << codec_name(o.codec);
                EXPECT_EQ(most_kept, first_time_round) << codec_name(o.codec);
                if (o.codec == Codec::pred) EXPECT_GT(most_kept, 0u);
                else EXPECT_EQ(most_kept, 0u);
            }
        }
        std::vector<std::uint16_t> half(floats), half_expected(floats);
        FramePlayer player(field);
        player.decode_frame_half(5, half.data());
        field->decode_frame_half(5, half_expected.data());
        EXPECT_EQ(half, half_expected);
        std::vector<float> buffer(floats);
        expect_error([&] { player.decode_frame(K, buffer.data()); }, {"frame 20 out of range [0, 20)"});
        expect_error([&] { player.decode_frame(0, nullptr); }, {"null output buffer"});
    }
    expect_error([&] { FramePlayer(nullptr); }, {"no field"});
    expect_error([&] { FramePlayer(encode_field(g, 24.0, frames, deep), -1); }, {"frame player: threads is -1, must be >= 0"});
}

// Players on their own threads share one Field.
TEST(FramePlayer, OnePerThreadOnOneField) {
    const Grid g = test::small_grid(24, 20, 18);
    const auto field = turbulent_field(g);
    const std::size_t floats = 3 * g.voxel_count();
    std::vector<std::vector<float>> expected(10, std::vector<float>(floats));
    for (int k = 0; k < 10; ++k) field->decode_frame(k, expected[std::size_t(k)].data());
    std::vector<int> mismatches(3, 0);
    std::vector<std::thread> players;
    for (int c = 0; c < 3; ++c)
        players.emplace_back([&, c] {
            FramePlayer player(field, c == 0 ? 2 : 1);
            std::vector<float> mine(floats);
            for (int k = 0; k < 30; ++k) {
                player.decode_frame((k + c) % 10, mine.data());
                mismatches[std::size_t(c)] += mine != expected[std::size_t((k + c) % 10)];
            }
        });
    for (std::thread& t : players) t.join();
    EXPECT_EQ(mismatches, std::vector<int>(3, 0));
}

}  // namespace
}  // namespace loopfield
