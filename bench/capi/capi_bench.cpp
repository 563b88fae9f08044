// Batch sampling throughput through the C ABI, against the C++ API in the same run.
//
//   loopfield_capi_bench [--asset FILE.lfld] [--points N] [--rounds R] [--save FILE.lfld] [--json]
//
// Without --asset it encodes a synthetic loop (64 x 64 x 96 voxels, K = 32, pred codec).
// Every row samples the same N world points at the same times (t advancing by 0.37
// frames per batch, as an engine's update does) and is given as points per second and
// as a ratio to the C++ Sampler::sample_batch. Baselines: memcpy of the points, and a
// hand-written trilinear sampler over two dense float32 frames (what an engine does with
// an uncompressed 3D texture). Then one point per call from 1 and 2 threads: a C++ Sampler
// per thread, an lf_sampler per thread, and the shared lf_sample, in points/s per thread.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <glm/glm.hpp>

#include "loopfield_bake.h"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/encoder.hpp"

using namespace loopfield;

namespace {

// Seconds per round of each variant. Rounds are interleaved, in forward order on even rounds
// and reverse order on odd ones, so that drift in the machine's load and which variant last
// filled the CPU caches fall on every variant alike; one warm-up round first.
std::vector<double> seconds_per_round(int rounds, const std::vector<std::function<void(int)>>& variants) {
    std::vector<double> total(variants.size(), 0.0);
    for (const auto& v : variants) v(-1);
    for (int r = 0; r < rounds; ++r)
        for (std::size_t j = 0; j < variants.size(); ++j) {
            const std::size_t i = r % 2 ? variants.size() - 1 - j : j;
            const auto t0 = std::chrono::steady_clock::now();
            variants[i](r);
            total[i] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
    for (double& t : total) t /= rounds;
    return total;
}

std::shared_ptr<const Field> synthetic_field() {
    Grid g;
    g.dims = {64, 64, 96};
    g.voxel_size = 0.05;
    const int K = 32;
    std::vector<Frame> frames(K, Frame(g.voxel_count()));
    for (int k = 0; k < K; ++k) {
        const double phase = 2 * M_PI * k / K;  // periodic, as a baked loop is
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const double px = x * 0.1, py = y * 0.1, pz = z * 0.1;
                    frames[k][g.index(x, y, z)] = glm::vec3(std::sin(px + phase) * std::cos(0.7 * pz),
                                                            std::cos(py - phase) * std::sin(0.5 * pz + phase),
                                                            1.0 + 0.3 * std::sin(0.3 * pz - phase + 0.2 * px));
                }
    }
    return encode_field(g, 24.0, frames, EncodeOptions{});
}

// Trilinear in space, linear in time, clamped: the dense float32 baseline.
struct DenseSampler {
    Grid grid;
    std::vector<float> a, b;  // frames floor(t) and floor(t) + 1
    float w = 0;
    glm::vec3 at(const std::vector<float>& f, int x, int y, int z) const {
        const float* v = &f[3 * grid.index(x, y, z)];
        return {v[0], v[1], v[2]};
    }
    void sample(const float* xyz, std::size_t n, float* out) const {
        const glm::ivec3 d = grid.dims;
        for (std::size_t i = 0; i < n; ++i) {
            glm::vec3 u = (glm::vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]) - glm::vec3(grid.origin)) /
                              float(grid.voxel_size) - 0.5f;
            u = glm::clamp(u, glm::vec3(0), glm::vec3(d - 1));
            const glm::ivec3 i0 = glm::max(glm::min(glm::ivec3(u), d - 2), glm::ivec3(0));  // dims >= 2
            const glm::vec3 f = u - glm::vec3(i0);
            glm::vec3 r[2];
            for (int s = 0; s < 2; ++s) {
                const std::vector<float>& fr = s ? b : a;
                const glm::vec3 c00 = glm::mix(at(fr, i0.x, i0.y, i0.z), at(fr, i0.x + 1, i0.y, i0.z), f.x);
                const glm::vec3 c10 = glm::mix(at(fr, i0.x, i0.y + 1, i0.z), at(fr, i0.x + 1, i0.y + 1, i0.z), f.x);
                const glm::vec3 c01 = glm::mix(at(fr, i0.x, i0.y, i0.z + 1), at(fr, i0.x + 1, i0.y, i0.z + 1), f.x);
                const glm::vec3 c11 =
                    glm::mix(at(fr, i0.x, i0.y + 1, i0.z + 1), at(fr, i0.x + 1, i0.y + 1, i0.z + 1), f.x);
                r[s] = glm::mix(glm::mix(c00, c10, f.y), glm::mix(c01, c11, f.y), f.z);
            }
            const glm::vec3 v = glm::mix(r[0], r[1], w);
            out[3 * i] = v.x;
            out[3 * i + 1] = v.y;
            out[3 * i + 2] = v.z;
        }
    }
};

// Points per second per thread when `threads` threads each run body(thread, round) at once,
// each over `points` points: the best of `rounds` rounds (after one warm-up), so a thread
// stalled by the other core's load does not count against a variant.
double per_thread_rate(int threads, int rounds, std::size_t points, const std::function<void(int, int)>& body) {
    double best = 0.0;
    for (int r = -1; r < rounds; ++r) {
        std::vector<std::thread> pool;
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < threads; ++i) pool.emplace_back([&, i] { body(i, r); });
        for (std::thread& t : pool) t.join();
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (r >= 0) best = std::max(best, double(points) / seconds);
    }
    return best;
}

void require_ok(lf_result r, const char* what) {
    if (r != LF_OK) {
        std::fprintf(stderr, "%s: %s: %s\n", what, lf_result_string(r), lf_last_error());
        std::exit(1);
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::string asset, save;
    std::size_t n = std::size_t(1) << 20;
    int rounds = 8;
    bool json = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--asset" && i + 1 < argc) asset = argv[++i];
        else if (a == "--save" && i + 1 < argc) save = argv[++i];
        else if (a == "--points" && i + 1 < argc) n = std::stoull(argv[++i]);
        else if (a == "--rounds" && i + 1 < argc) rounds = std::max(1, std::stoi(argv[++i]));
        else if (a == "--json") json = true;
        else {
            std::fprintf(stderr, "usage: %s [--asset F] [--points N] [--rounds R] [--save F] [--json]\n", argv[0]);
            return 2;
        }
    }
    const std::shared_ptr<const Field> field = asset.empty() ? synthetic_field() : Field::open(asset);
    if (!save.empty()) field->save(save);
    const Grid& g = field->grid();

    std::mt19937 rng(12345);
    std::vector<float> xyz(3 * n), out_cpp(3 * n), out_c(3 * n), out(3 * n);
    for (std::size_t i = 0; i < 3 * n; ++i) {
        const int axis = int(i % 3);
        std::uniform_real_distribution<float> d(float(g.bounds_min()[axis]), float(g.bounds_max()[axis]));
        xyz[i] = d(rng);
    }
    auto time_of = [](int round) { return 3.0 + 0.37 * (round + 1); };

    // The C ABI on the same asset bytes (borrowed in place: no copy).
    lf_field cfield = nullptr;
    require_ok(lf_field_open_memory(LF_HEADER_VERSION, field->data(), field->byte_size(), LF_BUFFER_BORROW, nullptr,
                                    &cfield),
               "lf_field_open_memory");

    Sampler sampler(field);
    DenseSampler dense{g, std::vector<float>(3 * g.voxel_count()), std::vector<float>(3 * g.voxel_count())};
    field->decode_frame(3, dense.a.data());
    field->decode_frame(4, dense.b.data());
    dense.w = 0.5f;
    const std::size_t single_n = std::min<std::size_t>(n, 200000);  // per-point calls: a subset, scaled
    const std::vector<double> t = seconds_per_round(
        rounds, {[&](int) { std::memcpy(out.data(), xyz.data(), xyz.size() * sizeof(float)); },
                 [&](int) { dense.sample(xyz.data(), n, out.data()); },
                 [&](int r) { sampler.sample_batch(time_of(r), xyz.data(), n, out_cpp.data()); },
                 [&](int r) {
                     require_ok(lf_sample_batch(cfield, time_of(r), xyz.data(), n, out_c.data()), "lf_sample_batch");
                 },
                 [&](int r) {
                     for (std::size_t i = 0; i < single_n; ++i)
                         require_ok(lf_sample(cfield, time_of(r), &xyz[3 * i], &out[3 * i]), "lf_sample");
                 }});
    const double copy = t[0], dense_s = t[1], cpp = t[2], cabi = t[3], csingle = t[4] * double(n) / double(single_n);
    const bool identical = std::memcmp(out_cpp.data(), out_c.data(), out_c.size() * sizeof(float)) == 0;

    // One point per call from 1 and 2 threads at once, as particle updates on job threads do:
    // a C++ Sampler per thread, an lf_sampler per thread (no lock), and lf_sample (which leases
    // one of the field's samplers per call, under its mutex). Each thread samples its own slice.
    struct ThreadRow {
        int threads;
        double cpp, sampler, shared;
    };
    std::vector<ThreadRow> thread_rows;
    for (int threads : {1, 2}) {
        const std::size_t m = single_n / std::size_t(threads);
        std::vector<Sampler> cpp_samplers;
        std::vector<lf_sampler> c_samplers(std::size_t(threads), nullptr);
        for (int i = 0; i < threads; ++i) {
            cpp_samplers.emplace_back(field);
            require_ok(lf_sampler_create(cfield, nullptr, &c_samplers[std::size_t(i)]), "lf_sampler_create");
        }
        auto slice = [&](int i) { return &xyz[3 * m * std::size_t(i)]; };
        ThreadRow row{threads, 0, 0, 0};
        row.cpp = per_thread_rate(threads, rounds, m, [&](int i, int r) {
            const float* p = slice(i);
            float v[3] = {0, 0, 0};
            for (std::size_t k = 0; k < m; ++k) {
                const glm::vec3 u = cpp_samplers[std::size_t(i)].sample(time_of(r), glm::dvec3(p[3 * k], p[3 * k + 1], p[3 * k + 2]));
                v[0] += u.x;
            }
            out[std::size_t(i)] = v[0];
        });
        row.sampler = per_thread_rate(threads, rounds, m, [&](int i, int r) {
            const float* p = slice(i);
            float v[3];
            for (std::size_t k = 0; k < m; ++k)
                require_ok(lf_sampler_sample(c_samplers[std::size_t(i)], time_of(r), &p[3 * k], v), "lf_sampler_sample");
        });
        row.shared = per_thread_rate(threads, rounds, m, [&](int i, int r) {
            const float* p = slice(i);
            float v[3];
            for (std::size_t k = 0; k < m; ++k) require_ok(lf_sample(cfield, time_of(r), &p[3 * k], v), "lf_sample");
        });
        for (lf_sampler c : c_samplers) lf_sampler_release(c);
        thread_rows.push_back(row);
    }
    lf_field_release(cfield);

    const double pps_cpp = double(n) / cpp;
    struct Row {
        const char* name;
        double seconds;
    } rows[] = {{"memcpy of the points (bandwidth ceiling)", copy},
                {"dense float32 trilinear, 2 frames (baseline)", dense_s},
                {"C++ Sampler::sample_batch", cpp},
                {"C ABI lf_sample_batch", cabi},
                {"C ABI lf_sample, one call per point", csingle}};
    if (json) {
        std::printf("{\"points\": %zu, \"codec\": \"%s\", \"cpp_points_per_s\": %.6g, \"capi_batch_points_per_s\": %.6g, "
                    "\"capi_single_points_per_s\": %.6g, \"dense_points_per_s\": %.6g, \"identical\": %s, \"per_thread\": [",
                    n, codec_name(field->codec()), pps_cpp, double(n) / cabi, double(n) / csingle,
                    double(n) / dense_s, identical ? "true" : "false");
        for (std::size_t i = 0; i < thread_rows.size(); ++i)
            std::printf("%s{\"threads\": %d, \"cpp_sampler\": %.6g, \"lf_sampler_sample\": %.6g, \"lf_sample\": %.6g}",
                        i ? ", " : "", thread_rows[i].threads, thread_rows[i].cpp, thread_rows[i].sampler,
                        thread_rows[i].shared);
        std::printf("]}\n");
        return identical ? 0 : 1;
    }
    std::printf("field %s: K = %d, %s, codec %s, %.1fx compressed; %zu points per batch, %d rounds\n",
                asset.empty() ? "(synthetic)" : asset.c_str(), field->frame_count(), describe(g).c_str(),
                codec_name(field->codec()), field->compression_ratio(), n, rounds);
    std::printf("%-46s %14s %12s\n", "", "points/s", "vs C++ API");
    for (const Row& row : rows)
        std::printf("%-46s %14.4g %11.3fx\n", row.name, double(n) / row.seconds, (double(n) / row.seconds) / pps_cpp);
    std::printf("C ABI batch output %s the C++ output\n", identical ? "is bit-identical to" : "DIFFERS from");
    std::printf("\none point per call, points/s per thread (%zu points over the threads; best of %d rounds)\n", single_n,
                rounds);
    std::printf("%-8s %16s %18s %16s %16s\n", "threads", "C++ Sampler", "lf_sampler_sample", "lf_sample", "sampler/lf_sample");
    for (const ThreadRow& r : thread_rows)
        std::printf("%-8d %16.4g %18.4g %16.4g %15.2fx\n", r.threads, r.cpp, r.sampler, r.shared, r.sampler / r.shared);
    return identical ? 0 : 1;
}
