// The C ABI under load, as a game uses it: many threads sampling one field (points and batches,
// random times) while others open, sample and release fields of their own. Every value must equal
// the single-threaded one, bit for bit. Bounded in time, not in work: the machine decides how
// much gets done, and nothing here is timed.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "loopfield_bake.h"

namespace {

constexpr int nx = 24, ny = 20, nz = 16, frames = 8;

lf_field make_field() {
    std::vector<float> data(std::size_t(frames) * nx * ny * nz * 3);
    for (int f = 0; f < frames; ++f)
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                for (int x = 0; x < nx; ++x) {
                    float* v = &data[3 * (std::size_t(f) * nx * ny * nz + std::size_t(x + nx * (y + ny * z)))];
                    v[0] = std::sin(0.3f * x + 0.7f * f);
                    v[1] = std::cos(0.2f * y - 0.5f * f) + 0.1f * z;
                    v[2] = 0.5f + 0.3f * std::sin(0.4f * z + 0.2f * x + 0.9f * f);
                }
    lf_grid g{};
    g.dims[0] = nx;
    g.dims[1] = ny;
    g.dims[2] = nz;
    g.voxel_size = 0.1;
    lf_sequence s = nullptr;
    EXPECT_EQ(lf_sequence_from_memory(LF_HEADER_VERSION, &g, 24.0, data.data(), data.size(), frames, LF_BUFFER_COPY, &s),
              LF_OK)
        << lf_last_error();
    lf_encode_options e;
    lf_encode_options_default(&e);
    e.brick = 8;
    e.frames_per_group = 4;
    lf_field f = nullptr;
    EXPECT_EQ(lf_encode(s, &e, &f), LF_OK) << lf_last_error();
    lf_sequence_release(s);
    return f;
}

struct Probe {
    double t;
    float xyz[3];
    float expected[3];
};

std::vector<Probe> probes(lf_field f, int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> x(-0.2f, 2.6f), y(-0.2f, 2.2f), z(-0.2f, 1.8f);
    std::uniform_real_distribution<double> t(-20.0, 20.0);
    std::vector<Probe> out(static_cast<std::size_t>(count));
    for (Probe& p : out) {
        p.t = t(rng);
        p.xyz[0] = x(rng);
        p.xyz[1] = y(rng);
        p.xyz[2] = z(rng);
        EXPECT_EQ(lf_sample(f, p.t, p.xyz, p.expected), LF_OK) << lf_last_error();
    }
    return out;
}

bool same(const float a[3], const float b[3]) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

}  // namespace

TEST(CapiStress, ManyThreadsSampleOneFieldWhileOthersOpenAndReleaseTheirOwn) {
    lf_field shared = make_field();
    ASSERT_NE(shared, nullptr);
    const std::vector<Probe> reference = probes(shared, 2000, 7);
    // Batches at one time: the reference from single points at that time.
    constexpr int batch = 256;
    std::vector<float> batch_xyz(3 * batch), batch_expected(3 * batch);
    const double batch_t = 3.25;
    for (int i = 0; i < batch; ++i) {
        for (int a = 0; a < 3; ++a) batch_xyz[std::size_t(3 * i + a)] = reference[std::size_t(i)].xyz[a];
        ASSERT_EQ(lf_sample(shared, batch_t, &batch_xyz[std::size_t(3 * i)], &batch_expected[std::size_t(3 * i)]), LF_OK);
    }
    const void* asset = nullptr;
    std::uint64_t asset_bytes = 0;
    ASSERT_EQ(lf_field_get_asset(shared, &asset, &asset_bytes), LF_OK);

    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
    std::atomic<long> mismatches{0}, failures{0}, samples{0}, opened{0};
    std::vector<std::thread> threads;
    for (int w = 0; w < 32; ++w)
        threads.emplace_back([&, w] {
            std::mt19937 rng(unsigned(100 + w));
            std::vector<float> out(3 * batch);
            while (std::chrono::steady_clock::now() < until) {
                if (lf_field_retain(shared) != LF_OK) ++failures;
                for (int k = 0; k < 64; ++k) {
                    const Probe& p = reference[rng() % reference.size()];
                    float v[3];
                    if (lf_sample(shared, p.t, p.xyz, v) != LF_OK) ++failures;
                    if (!same(v, p.expected)) ++mismatches;
                }
                if (lf_sample_batch(shared, batch_t, batch_xyz.data(), batch, out.data()) != LF_OK) ++failures;
                for (int i = 0; i < batch; ++i)
                    if (!same(&out[std::size_t(3 * i)], &batch_expected[std::size_t(3 * i)])) ++mismatches;
                samples += 64 + batch;
                if (lf_field_release(shared) != LF_OK) ++failures;
            }
        });
    for (int w = 0; w < 4; ++w)
        threads.emplace_back([&, w] {
            std::mt19937 rng(unsigned(900 + w));
            while (std::chrono::steady_clock::now() < until) {
                lf_field own = nullptr;
                if (lf_field_open_memory(LF_HEADER_VERSION, asset, asset_bytes, LF_BUFFER_COPY, nullptr, &own) != LF_OK) {
                    ++failures;
                    continue;
                }
                ++opened;
                for (int k = 0; k < 32; ++k) {
                    const Probe& p = reference[rng() % reference.size()];
                    float v[3];
                    if (lf_sample(own, p.t, p.xyz, v) != LF_OK) ++failures;
                    if (!same(v, p.expected)) ++mismatches;
                }
                if (lf_field_release(own) != LF_OK) ++failures;
            }
        });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(mismatches.load(), 0);
    EXPECT_EQ(failures.load(), 0);
    EXPECT_GT(samples.load(), 0);
    EXPECT_GT(opened.load(), 0);
    std::printf("stress: %ld samples from 32 threads, %ld fields opened, sampled and released by 4 more\n",
                samples.load(), opened.load());
    EXPECT_EQ(lf_field_release(shared), LF_OK);
}
