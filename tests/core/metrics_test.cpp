#include <cmath>
#include <cstdint>
#include <random>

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

// White noise, uniform in [-1, 1) per component, from mt19937's raw output (the same on every platform).
Sequence noise_sequence(glm::ivec3 dims, int frames, std::uint32_t seed) {
    std::mt19937 random(seed);
    auto uniform = [&] { return float(double(random()) / 2147483648.0 - 1.0); };
    Sequence s;
    s.grid.dims = dims;
    for (int f = 0; f < frames; ++f) {
        Frame frame(s.grid.voxel_count());
        for (glm::vec3& v : frame) {
            v.x = uniform();
            v.y = uniform();
            v.z = uniform();
        }
        s.frames.push_back(std::move(frame));
    }
    return s;
}

// Frames from a function of the voxel (x, y, z) and the frame index.
template <class F>
Sequence function_sequence(glm::ivec3 dims, int frames, const F& velocity) {
    Sequence s;
    s.grid.dims = dims;
    for (int t = 0; t < frames; ++t) {
        Frame frame(s.grid.voxel_count());
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) frame[s.grid.index(x, y, z)] = velocity(x, y, z, t);
        s.frames.push_back(std::move(frame));
    }
    return s;
}

void expect_all_second_list_ratios_one(const LoopMetrics& m) {
    EXPECT_EQ(m.seam_excess, 1.0);
    EXPECT_EQ(m.step_prominence, 1.0);
    EXPECT_EQ(m.detail, 1.0);
    EXPECT_EQ(m.high_k, 1.0);
    EXPECT_EQ(m.divergence_ratio, 1.0);
}

constexpr double kPi = 3.14159265358979323846;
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

    // The second list. The input's largest step is 1, the wrap's 3.
    EXPECT_DOUBLE_EQ(m.input_step_rms_max, 1.0);
    EXPECT_DOUBLE_EQ(m.seam_excess, 3.0);
    // Every voxel's steps are {1, 1, 1, 3}: median 1, largest 3. The input's 3 steps are all 1.
    EXPECT_DOUBLE_EQ(m.step_prominence, 3.0);
    // The 4 input frames allow a 3-frame sliding mean, about which a ramp has no detail; the loop's
    // wrap has some: frames {3, 0, 1} and {2, 3, 0} around t = 0 and 3.
    EXPECT_EQ(m.detail, INFINITY);
    EXPECT_DOUBLE_EQ(m.high_k, 1.0);  // 0 / 0: uniform fields have only k = 0
    // The input against itself, as a plain sequence: every ratio of the second list is 1.
    expect_all_second_list_ratios_one(measure_loop(in.grid, used, used, false));
}

TEST(Metrics, SeamExcessIsTheWorstStepOverTheInputsWorst) {
    // Input steps of RMS 1, 2, 1, 4 (vx uniform): the largest is 4.
    const Sequence in = uniform_sequence({3, 2, 1}, {{0, 0, 0}, {1, 0, 0}, {3, 0, 0}, {4, 0, 0}, {8, 0, 0}});
    const LoopMetrics self = measure_loop(in.grid, frame_pointers(in), frame_pointers(in), false);
    EXPECT_EQ(self.seam_excess, 1.0);
    EXPECT_EQ(self.input_step_rms_max, 4.0);
    EXPECT_DOUBLE_EQ(self.seam_ratio, 4.0 / 1.5);  // the first list's: over the median step
    // Taken periodically the sequence wraps from 8 back to 0: a step twice the input's worst.
    const LoopMetrics wrap = measure_loop(in.grid, frame_pointers(in), frame_pointers(in));
    EXPECT_EQ(wrap.seam_excess, 2.0);
    EXPECT_EQ(wrap.worst_step, 4);
    // A loop of the first three frames wraps by 3: below the input's worst, though above its median.
    const LoopMetrics short_loop = measure_loop(in.grid, frame_pointers(in, 0, 3), frame_pointers(in));
    EXPECT_EQ(short_loop.seam_excess, 0.75);
    EXPECT_EQ(short_loop.seam_ratio, 2.0);
}

TEST(Metrics, StepProminenceOfOneVoxelThatJumpsOncePerPeriod) {
    // A smooth loop of K = 8: vx a triangle wave 0 1 2 3 4 3 2 1 (plus x), so every step of every
    // voxel is 1, the wrap 1 -> 0 included. The jumping voxels also ramp vy = t, which wraps by
    // 7 - 0: their steps are sqrt(2) seven times and sqrt(1 + 49) once, a prominence of
    // sqrt(50 / 2) = 5. The input is the same smooth flow without the wrap (vy keeps rising):
    // every step of every voxel equals its others, a prominence of 1 in every window.
    const int K = 8;
    auto triangle = [](int t) { return float(std::min(t % 8, 8 - t % 8)); };
    auto make = [&](glm::ivec3 dims, int frames, int jumpers, bool wrap, bool half_still) {
        return function_sequence(dims, frames, [&](int x, int y, int z, int t) {
            const int v = x + dims.x * (y + dims.y * z);
            if (half_still && z >= dims.z / 2) return glm::vec3(float(x), 0, 0);  // never moves
            const bool jumper = v < jumpers;
            return glm::vec3(triangle(t) + float(x), jumper ? float(wrap ? t % K : t) : 0.0f, 0.0f);
        });
    };
    {
        // 64 voxels: the 99th percentile is the largest, the one jumping voxel's.
        const glm::ivec3 dims{4, 4, 4};
        const Sequence loop = make(dims, K, 1, true, false), in = make(dims, 2 * K + 1, 1, false, false);
        const LoopMetrics m = measure_loop(loop.grid, frame_pointers(loop), frame_pointers(in));
        EXPECT_DOUBLE_EQ(m.step_prominence, 5.0);
        EXPECT_EQ(measure_loop(in.grid, frame_pointers(in), frame_pointers(in), false).step_prominence, 1.0);
        // Without its jump the loop is as even as the input.
        const Sequence smooth = make(dims, K, 0, true, false);
        EXPECT_EQ(measure_loop(loop.grid, frame_pointers(smooth), frame_pointers(in)).step_prominence, 1.0);
    }
    {
        // 1000 voxels, the upper half still (median step 0: not moving, left out). Of the 500 that
        // move, the 99th percentile is the 495th smallest prominence: 5 with 10 jumpers (6 would
        // do), 1 with 4. Counting the still voxels it would be the 990th of 1000: 1 either way.
        const glm::ivec3 dims{10, 10, 10};
        const Sequence in = make(dims, 2 * K + 1, 10, false, true);
        const Sequence ten = make(dims, K, 10, true, true), four = make(dims, K, 4, true, true);
        EXPECT_DOUBLE_EQ(measure_loop(in.grid, frame_pointers(ten), frame_pointers(in)).step_prominence, 5.0);
        EXPECT_EQ(measure_loop(in.grid, frame_pointers(four), frame_pointers(in)).step_prominence, 1.0);
    }
}

TEST(Metrics, DetailOfAnAlternationIsExact) {
    // vx = a (-1)^t: the mean of 9 frames around t is a (-1)^t / 9, the fluctuation 8/9 of it.
    // A loop of K = 10 (even, so the alternation runs on through the wrap) with twice the
    // amplitude has 4 times the detail; one of the input's own frames repeated has none.
    auto alternation = [](float a) { return [a](int, int, int, int t) { return glm::vec3(t % 2 ? -a : a, 0, 0); }; };
    const glm::ivec3 dims{3, 2, 2};
    const Sequence in = function_sequence(dims, 20, alternation(1.0f));
    const Sequence loop = function_sequence(dims, 10, alternation(2.0f));
    EXPECT_DOUBLE_EQ(measure_loop(in.grid, frame_pointers(loop), frame_pointers(in)).detail, 4.0);
    const Sequence still = uniform_sequence(dims, std::vector<glm::vec3>(10, glm::vec3(1, 0, 0)));
    EXPECT_EQ(measure_loop(in.grid, frame_pointers(still), frame_pointers(in)).detail, 0.0);
    EXPECT_EQ(measure_loop(in.grid, frame_pointers(in), frame_pointers(in), false).detail, 1.0);
}

TEST(Metrics, DetailOfWhiteNoise) {
    // Stationary white noise: 1 against itself exactly, about 1 against another realisation (the
    // fluctuation about a 9-frame mean is 8/9 of the variance on either side). 49152 voxel
    // components over 24 frames: the sampling error of the ratio is about 0.3 %.
    const glm::ivec3 dims{16, 16, 16};
    const Sequence in = noise_sequence(dims, 40, 1);
    const LoopMetrics self = measure_loop(in.grid, frame_pointers(in), frame_pointers(in), false);
    expect_all_second_list_ratios_one(self);
    const Sequence other = noise_sequence(dims, 24, 2);
    const LoopMetrics m = measure_loop(in.grid, frame_pointers(other), frame_pointers(in));
    EXPECT_NEAR(m.detail, 1.0, 0.015);
    EXPECT_NEAR(m.high_k, 1.0, 0.015);  // white in space too: the same share above 0.25 cycles per voxel
    // Each loop frame the mean of k independent noise frames: variance, and so detail, 1/k.
    for (int k : {2, 4}) {
        const Sequence parts = noise_sequence(dims, 24 * k, std::uint32_t(10 + k));
        Sequence averaged;
        averaged.grid = in.grid;
        for (int t = 0; t < 24; ++t) {
            Frame f(in.grid.voxel_count(), glm::vec3(0.0f));
            for (int j = 0; j < k; ++j)
                for (std::size_t v = 0; v < f.size(); ++v) f[v] += parts.frames[std::size_t(k * t + j)][v] / float(k);
            averaged.frames.push_back(std::move(f));
        }
        const LoopMetrics a = measure_loop(in.grid, frame_pointers(averaged), frame_pointers(in));
        EXPECT_NEAR(a.detail, 1.0 / k, 0.015 / k) << "k = " << k;
        EXPECT_NEAR(a.high_k, 1.0 / k, 0.015 / k) << "k = " << k;
    }
}

TEST(Metrics, HighKCountsModesAboveAQuarterCyclePerVoxel) {
    // On 8 x 8 voxels (z of one voxel), cos(2 pi n x / 8) has |k| = n / 8 and mean square 1/2.
    auto wave = [](int n, int x) { return float(std::cos(2.0 * kPi * n * x / 8.0)); };
    const glm::ivec3 dims{8, 8, 1};
    // Input: n = 1 (below) and n = 3 (|k| = 0.375, above): high-k energy 1/2.
    const Sequence in = function_sequence(dims, 2, [&](int x, int, int, int) { return glm::vec3(wave(1, x) + wave(3, x), 0, 0); });
    // Loop: n = 3 at twice the amplitude (2); n = 2 exactly at |k| = 0.25, not above (0); and a
    // diagonal mode of k = (0.25, 0.25), |k| = 0.354, above (1/2): 2.5 in all, 5 times the input's.
    const Sequence loop = function_sequence(dims, 2, [&](int x, int y, int, int) {
        return glm::vec3(wave(1, x) + 2.0f * wave(3, x) + wave(2, x), 0, float(std::cos(2.0 * kPi * (2 * x + 2 * y) / 8.0)));
    });
    EXPECT_NEAR(measure_loop(in.grid, frame_pointers(loop), frame_pointers(in)).high_k, 5.0, 1e-5);
    // Odd sizes: on 5 x 3 voxels cos(2 pi 2 x / 5) (|k| = 0.4) counts, cos(2 pi y / 3) (0.333)
    // too, cos(2 pi x / 5) (0.2) does not.
    const glm::ivec3 odd{5, 3, 1};
    auto odd_wave = [](double k, int i) { return float(std::cos(2.0 * kPi * k * i)); };
    const Sequence odd_in = function_sequence(odd, 2, [&](int x, int, int, int) { return glm::vec3(odd_wave(0.4, x), 0, 0); });
    const Sequence odd_loop = function_sequence(odd, 2, [&](int x, int y, int, int) {
        return glm::vec3(odd_wave(0.4, x) + odd_wave(0.2, x), odd_wave(1.0 / 3.0, y), 0);
    });
    EXPECT_NEAR(measure_loop(odd_in.grid, frame_pointers(odd_loop), frame_pointers(odd_in)).high_k, 2.0, 1e-5);
}

TEST(Metrics, HighKOfAPhaseBoundary) {
    // A smooth flow, no noise: waves along x and y travelling with period 32 frames, one of them
    // above 0.25 cycles per voxel so that the input has high-k energy of its own.
    const glm::ivec3 dims{16, 16, 8};
    auto flow = [](int x, int y, int, int t) {
        const double phase = 2.0 * kPi * t / 32.0;
        return glm::vec3(float(std::sin(2.0 * kPi * x / 16.0 + phase)), float(0.3 * std::sin(2.0 * kPi * 5 * y / 16.0 + phase)),
                         float(std::cos(2.0 * kPi * y / 16.0 - phase)));
    };
    const Sequence in = function_sequence(dims, 64, flow);
    // Every frame of the input has the same spectrum, so a loop of any of its frames keeps it.
    const Sequence plain = function_sequence(dims, 16, flow);
    EXPECT_NEAR(measure_loop(in.grid, frame_pointers(plain), frame_pointers(in)).high_k, 1.0, 1e-4);
    // Half the grid (x >= 8) 16 frames later: the field changes sign across two planes.
    const Sequence split =
        function_sequence(dims, 16, [&](int x, int y, int z, int t) { return flow(x, y, z, x < 8 ? t : t + 16); });
    EXPECT_GT(measure_loop(in.grid, frame_pointers(split), frame_pointers(in)).high_k, 2.0);
}

TEST(Metrics, TheSameForAnyThreadCount) {
    // 30 x 20 x 17 voxels: several voxel blocks; 7 and 12 frames: several FFTs per thread.
    const Sequence in = noise_sequence({30, 20, 17}, 12, 5), loop = noise_sequence({30, 20, 17}, 7, 6);
    const LoopMetrics a = measure_loop(in.grid, frame_pointers(loop), frame_pointers(in), true, 1);
    const LoopMetrics b = measure_loop(in.grid, frame_pointers(loop), frame_pointers(in), true, 3);
    EXPECT_EQ(a.seam_excess, b.seam_excess);
    EXPECT_EQ(a.step_prominence, b.step_prominence);
    EXPECT_EQ(a.detail, b.detail);
    EXPECT_EQ(a.high_k, b.high_k);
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
    EXPECT_DOUBLE_EQ(m.divergence_faces_ratio, 0.5);     // x = 0 and 3: the axes of one voxel have no faces
    EXPECT_DOUBLE_EQ(m.divergence_interior_ratio, 0.5);  // x = 1 and 2
}

// The divergence by place: on a 5 x 5 x 5 grid, the outermost layer is the 98 voxels with a
// coordinate 0 or 4, the interior the other 27. A loop whose only change from the input is one
// face voxel's x velocity has the input's divergence inside, and more in the outermost layer.
TEST(Metrics, DivergenceAtTheFacesAndInside) {
    Sequence in;
    in.grid.dims = {5, 5, 5};
    Frame f(in.grid.voxel_count());
    for (int z = 0; z < 5; ++z)
        for (int y = 0; y < 5; ++y)
            for (int x = 0; x < 5; ++x) f[in.grid.index(x, y, z)] = glm::vec3(float(x * x), float(y), 0.0f);
    in.frames = {f, f};
    Sequence loop = in;
    for (Frame& fr : loop.frames) fr[in.grid.index(0, 2, 2)].x -= 3.0f;  // on the -x face; its derivative reaches x = 1
    const LoopMetrics m = measure_loop(in.grid, frame_pointers(loop), frame_pointers(in));
    // Voxel (1, 2, 2) is inside: its central derivative grows by 3 / 2.
    EXPECT_GT(m.divergence_interior_ratio, 1.0);
    EXPECT_GT(m.divergence_faces_ratio, 1.0);
    // Inside: d vx / dx = 2x is 2, 4, 6 at x = 1, 2, 3, d vy / dy = 1, over 27 voxels (9 per x);
    // one of those 9 at x = 1 has 2 + 1 + 1.5 = 4.5 instead of 3.
    const double in_inside = std::sqrt((9 * 9.0 + 9 * 25.0 + 9 * 49.0) / 27.0);
    const double loop_inside = std::sqrt((8 * 9.0 + 4.5 * 4.5 + 9 * 25.0 + 9 * 49.0) / 27.0);
    EXPECT_NEAR(m.divergence_interior_ratio, loop_inside / in_inside, 1e-12);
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

namespace {
// Noise frames made on demand, counting how many are alive at once.
class CountingSource final : public FrameSource {
public:
    CountingSource(const Sequence& frames) : frames_(frames) {}
    const Grid& grid() const override { return frames_.grid; }
    double fps() const override { return 24.0; }
    int frame_count() const override { return frames_.frame_count(); }
    std::shared_ptr<const Frame> load(int index) override {
        ++loads;
        peak_alive = std::max(peak_alive, ++*alive_);
        return std::shared_ptr<const Frame>(new Frame(frames_.frames.at(std::size_t(index))),
                                            [alive = alive_](const Frame* f) {
                                                --*alive;
                                                delete f;
                                            });
    }
    int loads = 0, peak_alive = 0;

private:
    const Sequence& frames_;
    std::shared_ptr<int> alive_ = std::make_shared<int>(0);
};

void expect_same_metrics(const LoopMetrics& a, const LoopMetrics& b) {
    for_each_metric(a, [&, i = 0](const char* name, auto value, const char*) mutable {
        int j = 0;
        for_each_metric(b, [&](const char*, auto other, const char*) {
            if (j++ == i) EXPECT_EQ(double(value), double(other)) << name;
        });
        ++i;
    });
}
}  // namespace

TEST(Metrics, StreamedFromSourcesGiveTheSameFiguresHoldingAFewFrames) {
    // 30 x 20 x 17 voxels, 12 input and 7 loop frames, as above; the loop is measured against
    // input frames 2 .. 10 through a FrameRange.
    const Sequence in = noise_sequence({30, 20, 17}, 12, 5), loop = noise_sequence({30, 20, 17}, 7, 6);
    for (int threads : {1, 3}) {
        for (bool periodic : {true, false}) {
            const LoopMetrics held = measure_loop(in.grid, frame_pointers(loop), frame_pointers(in, 2, 9), periodic, threads);
            CountingSource loop_source(loop), input_source(in);
            FrameRange used(input_source, 2, 9);
            std::vector<int> passes;
            expect_same_metrics(measure_loop(loop_source, used, periodic, threads,
                                             [&](int done, int total) {
                                                 EXPECT_EQ(total, 9);
                                                 passes.push_back(done);
                                             }),
                                held);
            EXPECT_EQ(passes, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9}));
            // One frame per step, a sliding window's in, out and current frame, or an FFT batch of two per thread.
            EXPECT_LE(loop_source.peak_alive, std::max(3, 2 * threads)) << threads;
            EXPECT_LE(input_source.peak_alive, std::max(3, 2 * threads)) << threads;
            EXPECT_GT(loop_source.loads, 7);  // streamed: the frames are read again by each measure
        }
    }
    SequenceSource loop_source(loop);
    EXPECT_EQ(step_rms(loop_source, true), step_rms(loop.grid, frame_pointers(loop), true));
}

TEST(Metrics, StreamedSourcesAreChecked) {
    const Sequence in = noise_sequence({4, 3, 2}, 5, 1), other = noise_sequence({4, 3, 3}, 5, 2);
    SequenceSource in_source(in), other_source(other);
    EXPECT_ERROR_WITH(measure_loop(in_source, other_source), "the input's grid (4 x 3 x 3");
    EXPECT_ERROR_WITH(FrameRange(in_source, 2, 4), "frames [2, 6) are outside the 5 frames");
    FrameRange one(in_source, 4, 1);
    EXPECT_ERROR_WITH(measure_loop(one, in_source), "metrics: loop has 1 frames, needs at least 2");
    EXPECT_ERROR_WITH(one.load(1), "frame 1 requested, the range has 1 frames");
    Sequence nan = in;
    nan.frames[3][5].z = INFINITY;
    SequenceSource nan_source(nan);
    FrameRange late(nan_source, 1, 4);
    EXPECT_ERROR_WITH(measure_loop(in_source, late), "metrics: input frame 2: voxel (1, 1, 0) has vz = inf");
}
