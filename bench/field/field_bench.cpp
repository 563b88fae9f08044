// bench/field: the compressed looped field against its baselines, measured in one run.
//
//   loopfield_field_bench [--input loop.npy|loop.lfld] [--synthetic plume|turbulent|...]
//                         [--tolerances 0.01,0.001] [--json]
//
// For every codec and tolerance: the ratio (dense float32 bytes / asset bytes, headers
// and tables included), the error reached (measured here, against the original), encode
// speed, decode_frame speed against a memcpy of the same output bytes, and sampling speed
// against dense float32 trilinear sampling of the same frames (coherent emitter particles
// and random points, steady state over the second of two loops). Beside them: zfp-3D
// (per frame) and zfp-4D on the whole array through libzfp, and SZ3 on the whole array
// and on units (bench/field/sz3_baseline.py, PyPI pysz), each at its best accuracy
// setting that still meets the same bound.
#include <unistd.h>
#include <zfp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/encoder.hpp"
#include "loopfield/io/npy.hpp"
#include "synthetic_fields.hpp"

namespace lf = loopfield;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// Best of `reps` runs of f, in seconds (the least disturbed by the other users of the machine).
double best_time(int reps, const std::function<void()>& f) {
    double best = 1e300;
    for (int r = 0; r < reps; ++r) {
        const auto t0 = Clock::now();
        f();
        best = std::min(best, seconds_since(t0));
    }
    return best;
}

struct Input {
    std::string name;
    lf::Grid grid;
    double fps = 24.0;
    std::vector<lf::Frame> frames;
};

double max_speed(const std::vector<lf::Frame>& frames) {
    double m = 0.0;
    for (const auto& f : frames)
        for (const auto& v : f) m = std::max(m, std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z));
    return m;
}

struct Errors {
    double max_rel = 0.0, rms_rel = 0.0;
};

/// Vector errors over every voxel and frame, relative to the largest speed; `decoded` is K frames of 3 floats per voxel.
Errors measure(const std::vector<lf::Frame>& original, const std::function<const float*(int)>& decoded, double vmax) {
    double max_err = 0.0, sum = 0.0, n = 0.0;
    for (std::size_t k = 0; k < original.size(); ++k) {
        const float* d = decoded(int(k));
        for (std::size_t i = 0; i < original[k].size(); ++i) {
            const double dx = d[3 * i] - double(original[k][i].x), dy = d[3 * i + 1] - double(original[k][i].y),
                         dz = d[3 * i + 2] - double(original[k][i].z);
            const double sq = dx * dx + dy * dy + dz * dz;
            max_err = std::max(max_err, std::sqrt(sq));
            sum += sq;
            n += 1.0;
        }
    }
    return {max_err / vmax, std::sqrt(sum / n) / vmax};
}

/// Dense float32 trilinear sampling with DESIGN.md's conventions (clamp): the baseline.
class DenseSampler {
public:
    explicit DenseSampler(const Input& in) : grid_(in.grid), frames_(in.frames) {}
    void sample_batch(double t, const float* xyz, std::size_t count, float* out) const {
        const int K = int(frames_.size());
        double tau = std::fmod(t, double(K));
        if (tau < 0.0) tau += K;
        if (!(tau < K)) tau = 0.0;
        const int f0 = std::min(int(tau), K - 1), f1 = f0 + 1 == K ? 0 : f0 + 1;
        const float w = float(tau - f0);
        const float* a = &frames_[std::size_t(f0)][0].x;
        const float* b = &frames_[std::size_t(f1)][0].x;
        const glm::ivec3 n = grid_.dims;
        const double inv_h = 1.0 / grid_.voxel_size;
        const std::size_t sy = 3 * std::size_t(n.x), sz = sy * std::size_t(n.y);
        for (std::size_t i = 0; i < count; ++i) {
            int i0[3], step[3];
            float f[3];
            for (int ax = 0; ax < 3; ++ax) {
                double u = (double(xyz[3 * i + ax]) - grid_.origin[ax]) * inv_h - 0.5;
                u = std::clamp(u, 0.0, double(n[ax] - 1));
                i0[ax] = std::min(int(u), std::max(n[ax] - 2, 0));
                step[ax] = n[ax] > 1 ? 1 : 0;
                f[ax] = float(u - i0[ax]);
            }
            const std::size_t base = 3 * std::size_t(i0[0]) + sy * std::size_t(i0[1]) + sz * std::size_t(i0[2]);
            const std::size_t dx = 3 * std::size_t(step[0]), dy = sy * std::size_t(step[1]), dz = sz * std::size_t(step[2]);
            for (int c = 0; c < 3; ++c) {
                auto tri = [&](const float* p) {
                    p += base + std::size_t(c);
                    const float c00 = p[0] + (p[dx] - p[0]) * f[0], c10 = p[dy] + (p[dy + dx] - p[dy]) * f[0];
                    const float c01 = p[dz] + (p[dz + dx] - p[dz]) * f[0];
                    const float c11 = p[dz + dy] + (p[dz + dy + dx] - p[dz + dy]) * f[0];
                    const float e0 = c00 + (c10 - c00) * f[1], e1 = c01 + (c11 - c01) * f[1];
                    return e0 + (e1 - e0) * f[2];
                };
                const float va = tri(a), vb = tri(b);
                out[3 * i + std::size_t(c)] = va + (vb - va) * w;
            }
        }
    }

private:
    const lf::Grid& grid_;
    const std::vector<lf::Frame>& frames_;
};

/// The particle workloads: per step a time and `count` points, over two loops.
struct Workload {
    std::vector<double> times;
    std::vector<std::vector<float>> points;
    std::size_t count = 0;
};

/// An emitter's particles advected by the field itself (so they follow the flow, as in a
/// game), respawned at the emitter when they leave the domain or age; stored in emission
/// order. The game runs at twice the field's frame rate: half a frame per step.
Workload coherent_workload(const Input& in, std::size_t count) {
    Workload w;
    w.count = count;
    const DenseSampler dense(in);
    const int steps = 4 * int(in.frames.size());
    const glm::dvec3 lo = in.grid.bounds_min(), hi = in.grid.bounds_max(), size = hi - lo;
    const double vmax = std::max(max_speed(in.frames), 1e-30);
    const double scale = 0.5 * in.grid.voxel_size / vmax;  // the fastest particle moves half a voxel a step
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    auto spawn = [&](float* p) {
        p[0] = float(lo.x + size.x * (0.5 + 0.25 * u(rng)));
        p[1] = float(lo.y + size.y * (0.5 + 0.25 * u(rng)));
        p[2] = float(lo.z + size.z * (0.15 + 0.2 * u(rng)));
    };
    std::vector<float> p(3 * count), v(3 * count);
    std::vector<int> age(count);
    for (std::size_t i = 0; i < count; ++i) spawn(&p[3 * i]), age[i] = int(i % 200);
    for (int s = 0; s < steps; ++s) {
        const double t = 0.5 * s;
        w.times.push_back(t);
        w.points.push_back(p);
        dense.sample_batch(t, p.data(), count, v.data());
        for (std::size_t i = 0; i < count; ++i) {
            bool out = ++age[i] > 200;
            for (int a = 0; a < 3; ++a) {
                p[3 * i + a] += float(v[3 * i + a] * scale * 4.0);
                out = out || p[3 * i + a] < lo[a] || p[3 * i + a] > hi[a];
            }
            if (out) spawn(&p[3 * i]), age[i] = 0;
        }
    }
    return w;
}

/// Points uniformly random over the domain, new every step.
Workload random_workload(const Input& in, std::size_t count) {
    Workload w;
    w.count = count;
    const int steps = 4 * int(in.frames.size());
    const glm::dvec3 lo = in.grid.bounds_min(), hi = in.grid.bounds_max();
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int s = 0; s < steps; ++s) {
        w.times.push_back(0.5 * s);
        std::vector<float> p(3 * count);
        for (std::size_t i = 0; i < count; ++i)
            for (int a = 0; a < 3; ++a) p[3 * i + std::size_t(a)] = float(lo[a] + (hi[a] - lo[a]) * u(rng));
        w.points.push_back(std::move(p));
    }
    return w;
}

/// Seconds for the second half of the steps (steady state: the first loop warms up).
template <class Sample>
double time_workload(const Workload& w, Sample&& sample) {
    std::vector<float> out(3 * w.count);
    const std::size_t half = w.times.size() / 2;
    for (std::size_t s = 0; s < half; ++s) sample(w.times[s], w.points[s].data(), w.count, out.data());
    const auto t0 = Clock::now();
    for (std::size_t s = half; s < w.times.size(); ++s) sample(w.times[s], w.points[s].data(), w.count, out.data());
    return seconds_since(t0);
}

/// The best of three rounds of A then B: the machine is shared, and its speed drifts between
/// runs by more than the effects measured, so each ratio compares runs made side by side.
template <class A, class B>
std::pair<double, double> time_interleaved(const Workload& w, A&& a, B&& b) {
    double best_a = 1e300, best_b = 1e300;
    for (int round = 0; round < 3; ++round) {
        best_a = std::min(best_a, time_workload(w, a));
        best_b = std::min(best_b, time_workload(w, b));
    }
    return {best_a, best_b};
}

// ---- zfp on the whole array (the baseline: no units, no random access) ----

struct ZfpResult {
    std::size_t bytes = 0;
    std::vector<float> decoded;  // K frames, 3 floats per voxel
    double encode_s = 0.0, decode_s = 0.0;
};

ZfpResult zfp_whole(const Input& in, bool four_d, double accuracy) {
    const glm::ivec3 n = in.grid.dims;
    const std::size_t K = in.frames.size(), voxels = in.grid.voxel_count();
    std::vector<float> all(K * voxels * 3);
    for (std::size_t k = 0; k < K; ++k) std::memcpy(&all[k * voxels * 3], &in.frames[k][0].x, voxels * 12);
    ZfpResult r;
    r.decoded.assign(all.size(), 0.0f);
    zfp_stream* zfp = zfp_stream_open(nullptr);
    zfp_stream_set_accuracy(zfp, accuracy);
    const std::ptrdiff_t sy = 3 * n.x, sz = sy * n.y, st = sz * n.z;
    const std::size_t arrays = four_d ? 1 : K;
    for (std::size_t a = 0; a < arrays; ++a)
        for (int c = 0; c < 3; ++c) {
            auto make = [&](float* base) {
                zfp_field* f = four_d ? zfp_field_4d(base, zfp_type_float, std::size_t(n.x), std::size_t(n.y),
                                                     std::size_t(n.z), K)
                                      : zfp_field_3d(base, zfp_type_float, std::size_t(n.x), std::size_t(n.y),
                                                     std::size_t(n.z));
                if (four_d)
                    zfp_field_set_stride_4d(f, 3, sy, sz, st);
                else
                    zfp_field_set_stride_3d(f, 3, sy, sz);
                return f;
            };
            zfp_field* src = make(&all[a * std::size_t(st)] + c);
            std::vector<std::uint8_t> buffer(zfp_stream_maximum_size(zfp, src));
            bitstream* bs = stream_open(buffer.data(), buffer.size());
            zfp_stream_set_bit_stream(zfp, bs);
            zfp_stream_rewind(zfp);
            auto t0 = Clock::now();
            const std::size_t bytes = zfp_compress(zfp, src);
            r.encode_s += seconds_since(t0);
            r.bytes += bytes;
            zfp_field* dst = make(&r.decoded[a * std::size_t(st)] + c);
            zfp_stream_rewind(zfp);
            t0 = Clock::now();
            zfp_decompress(zfp, dst);
            r.decode_s += seconds_since(t0);
            stream_close(bs);
            zfp_field_free(src);
            zfp_field_free(dst);
        }
    zfp_stream_close(zfp);
    return r;
}

struct Row {
    std::string name;
    double tolerance = 0.0;
    json figures;
};

std::string format_row(const Row& r) {
    auto num = [&](const char* key, const char* fmt) {
        if (!r.figures.contains(key) || r.figures[key].is_null()) return std::string("      -");
        char buf[32];
        std::snprintf(buf, sizeof buf, fmt, r.figures[key].get<double>());
        return std::string(buf);
    };
    char head[48];
    std::snprintf(head, sizeof head, "%-12s %6.3g%%", r.name.c_str(), r.tolerance * 100.0);
    return std::string(head) + " " + num("ratio", "%8.1f") + " " + num("max_rel_error", "%9.2e") + " " +
           num("rms_rel_error", "%9.2e") + " " + num("encode_mb_s", "%7.1f") + " " + num("decode_frame_gb_s", "%7.3f") +
           " " + num("decode_vs_memcpy", "%7.3f") + " " + num("decode_vs_memcpy_2t", "%7.3f") + " " +
           num("decode_sequential_vs_memcpy", "%7.3f") + " " + num("decode_player_vs_memcpy", "%7.3f") + " " +
           num("decode_player_vs_memcpy_2t", "%7.3f") + " " + num("sample_coherent_vs_dense", "%7.2f") + " " + num("sample_random_vs_dense", "%7.2f");
}

Input load_input(const std::string& path, const std::string& synthetic, glm::ivec3 dims, int K) {
    Input in;
    if (!path.empty()) {
        in.name = path;
        const std::string ext = std::filesystem::path(path).extension().string();
        if (ext == ".lfld") {
            const auto f = lf::Field::open(path);
            in.grid = f->grid();
            in.fps = f->fps();
            in.frames = f->decode_all();
        } else {
            lf::Sequence s = lf::io::read_npy(path);
            in.grid = s.grid;
            in.fps = s.fps;
            in.frames = std::move(s.frames);
        }
        return in;
    }
    in.name = "synthetic " + synthetic;
    in.grid.dims = dims;
    in.grid.voxel_size = 1.0 / std::max({dims.x, dims.y, dims.z});
    in.frames = lf::synthetic::make(synthetic, in.grid, K);
    return in;
}

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string item; std::getline(ss, item, ',');)
        if (!item.empty()) out.push_back(item);
    return out;
}

}  // namespace

int main(int argc, char** argv) try {
    std::string input, synthetic = "plume", tolerance_list = "0.01,0.001", codec_list = "raw,half,quant8,quant16,zfp3d,zfp4d,pred";
    glm::ivec3 dims{50, 50, 100};
    int K = 60, brick = 16, group = 8;
    std::size_t particles = 20000;
    bool as_json = false, sz3 = true, sz3_units = true, ratios_only = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw lf::Error("option " + a + " needs a value");
            return argv[++i];
        };
        if (a == "--input") input = value();
        else if (a == "--synthetic") synthetic = value();
        else if (a == "--dims") {
            const auto d = split(value());
            if (d.size() != 3) throw lf::Error("--dims takes nx,ny,nz");
            dims = {std::stoi(d[0]), std::stoi(d[1]), std::stoi(d[2])};
        } else if (a == "--frames") K = std::stoi(value());
        else if (a == "--tolerances") tolerance_list = value();
        else if (a == "--codecs") codec_list = value();
        else if (a == "--brick") brick = std::stoi(value());
        else if (a == "--frames-per-group") group = std::stoi(value());
        else if (a == "--particles") particles = std::size_t(std::stoul(value()));
        else if (a == "--json") as_json = true;
        else if (a == "--no-sz3") sz3 = false;
        else if (a == "--ratios-only") ratios_only = true, sz3 = false;
        else if (a == "--no-sz3-units") sz3_units = false;
        else if (a == "--help" || a == "-h") {
            std::printf(
                "usage: loopfield_field_bench [--input loop.npy|loop.lfld | --synthetic plume|turbulent|smooth "
                "--dims 50,50,100 --frames 60]\n  [--tolerances 0.01,0.001] [--codecs quant8,...,pred] [--brick 16] "
                "[--frames-per-group 8]\n  [--particles 20000] [--json] [--no-sz3] [--no-sz3-units]\n");
            return 0;
        } else
            throw lf::Error("unknown option " + a + " (see --help)");
    }
    const Input in = load_input(input, synthetic, dims, K);
    K = int(in.frames.size());
    const std::size_t voxels = in.grid.voxel_count(), frame_bytes = voxels * 12;
    const double dense_bytes = double(frame_bytes) * K;
    const double vmax = max_speed(in.frames);
    std::vector<double> tolerances;
    for (const auto& t : split(tolerance_list)) tolerances.push_back(std::stod(t));

    // Baselines measured in this run.
    std::vector<float> frame_out(voxels * 3), frame_copy(voxels * 3);
    const double memcpy_s = best_time(20, [&] {
        for (int k = 0; k < K; ++k) std::memcpy(frame_copy.data(), &in.frames[std::size_t(k)][0].x, frame_bytes);
    }) / K;
    const double memcpy_gb_s = frame_bytes / memcpy_s / 1e9;
    const DenseSampler dense(in);
    if (ratios_only) particles = 1;
    const Workload coherent = coherent_workload(in, particles), random = random_workload(in, particles);
    auto dense_batch = [&](double t, const float* p, std::size_t n, float* o) { dense.sample_batch(t, p, n, o); };
    const double dense_coherent_s = std::min(time_workload(coherent, dense_batch), time_workload(coherent, dense_batch));
    const double dense_random_s = std::min(time_workload(random, dense_batch), time_workload(random, dense_batch));
    const double samples = double(coherent.count) * double(coherent.times.size() / 2);

    json report = {{"input", in.name},
                   {"dims", {in.grid.dims.x, in.grid.dims.y, in.grid.dims.z}},
                   {"frames", K},
                   {"dense_bytes", dense_bytes},
                   {"max_speed", vmax},
                   {"brick", brick},
                   {"frames_per_group", group},
                   {"baselines",
                    {{"memcpy_frame_gb_s", memcpy_gb_s},
                     {"dense_coherent_ns_per_sample", dense_coherent_s / samples * 1e9},
                     {"dense_random_ns_per_sample", dense_random_s / samples * 1e9},
                     {"particles", particles},
                     {"steps_timed", coherent.times.size() / 2}}},
                   {"codecs", json::object()}};
    std::vector<Row> rows;
    std::size_t sampler_cache_bytes = 0;

    for (const std::string& name : split(codec_list)) {
        const lf::Codec codec = lf::parse_codec(name);
        const std::vector<double> tols = lf::codec_is_lossy(codec) ? tolerances : std::vector<double>{0.0};
        for (double tol : tols) {
            lf::EncodeOptions o;
            o.codec = codec;
            o.tolerance = tol > 0 ? tol : 0.01;
            o.brick = brick;
            o.frames_per_group = group;
            o.threads = 1;
            std::shared_ptr<const lf::Field> field;
            const double encode_s = best_time(1, [&] { field = lf::encode_field(in.grid, in.fps, in.frames, o, "{}"); });
            std::vector<float> all(std::size_t(K) * voxels * 3);
            for (int k = 0; k < K; ++k) field->decode_frame(k, &all[std::size_t(k) * voxels * 3], 1);
            const Errors e = measure(in.frames, [&](int k) { return &all[std::size_t(k) * voxels * 3]; }, vmax);
            const lf::Field::UnitCounts counts = field->unit_counts();
            if (ratios_only) {
                const json f = {{"ratio", dense_bytes / double(field->byte_size())}, {"max_rel_error", e.max_rel},
                                {"rms_rel_error", e.rms_rel}, {"encode_mb_s", dense_bytes / 1e6 / encode_s},
                                {"units", {{"constant", counts.constant}, {"exact", counts.exact}, {"coded", counts.coded}}}};
                report["codecs"][name][std::to_string(tol)] = f;
                rows.push_back({name, tol, f});
                std::fprintf(stderr, "  %s\n", format_row(rows.back()).c_str());
                continue;
            }
            // Baselines again beside each measurement: the machine is shared, so a ratio is only
            // fair between runs made at the same moment.
            auto memcpy_now = [&] {
                return best_time(5, [&] {
                    for (int k = 0; k < K; ++k) std::memcpy(frame_copy.data(), &in.frames[std::size_t(k)][0].x, frame_bytes);
                }) / K;
            };
            const double memcpy_before = memcpy_now();
            const double decode_s = best_time(3, [&] {
                for (int k = 0; k < K; ++k) field->decode_frame(k, frame_out.data(), 1);
            }) / K;
            const double decode_2t_s = best_time(3, [&] {
                for (int k = 0; k < K; ++k) field->decode_frame(k, frame_out.data(), 2);
            }) / K;
            lf::Sampler sampler(field);
            sampler_cache_bytes = sampler.cache_bytes();
            // Frames in order through a Sampler's unit cache (a texture streamed frame after frame),
            // in steady state with room for two frame groups: each unit is decoded once per group.
            // (The default cache may hold a small loop whole, and then times copies alone.)
            lf::SamplerOptions two_groups;
            two_groups.cache_bytes = 2 * std::size_t(field->frames_per_group()) * frame_bytes;
            lf::Sampler player(field, two_groups);
            for (int k = 0; k < K; ++k) player.decode_frame(k, frame_out.data());
            const double sequential_s = best_time(2, [&] {
                for (int k = 0; k < K; ++k) player.decode_frame(k, frame_out.data());
            }) / K;
            // Frames in order through a FramePlayer (what it keeps: the frames the next ones are
            // predicted from), from a fresh player each round, on 1 and 2 threads.
            auto play = [&](int threads) {
                return best_time(3, [&] {
                    lf::FramePlayer player(field, threads);
                    for (int k = 0; k < K; ++k) player.decode_frame(k, frame_out.data());
                }) / K;
            };
            const double player_s = play(1), player_2t_s = play(2);
            auto field_batch = [&](double t, const float* p, std::size_t n, float* out) { sampler.sample_batch(t, p, n, out); };
            const double memcpy_here = std::min(memcpy_before, memcpy_now());
            const auto [coherent_s, dense_coherent_here] = time_interleaved(coherent, field_batch, dense_batch);
            const std::uint64_t decodes_before = sampler.unit_decodes();
            const auto [random_s, dense_random_here] = time_interleaved(random, field_batch, dense_batch);
            json f = {{"ratio", dense_bytes / double(field->byte_size())},
                      {"bytes", field->byte_size()},
                      {"max_rel_error", e.max_rel},
                      {"rms_rel_error", e.rms_rel},
                      {"recorded_max_rel_error", field->max_rel_error()},
                      {"encode_mb_s", dense_bytes / 1e6 / encode_s},
                      {"decode_frame_gb_s", frame_bytes / decode_s / 1e9},
                      {"decode_vs_memcpy", memcpy_here / decode_s},
                      {"decode_vs_memcpy_2t", memcpy_here / decode_2t_s},
                      {"decode_sequential_vs_memcpy", memcpy_here / sequential_s},
                      {"decode_player_vs_memcpy", memcpy_here / player_s},
                      {"decode_player_vs_memcpy_2t", memcpy_here / player_2t_s},
                      {"sample_coherent_vs_dense", dense_coherent_here / coherent_s},
                      {"sample_random_vs_dense", dense_random_here / random_s},
                      {"random_unit_decodes_per_step", double(sampler.unit_decodes() - decodes_before) / double(2 * random.times.size())},
                      {"units", {{"constant", counts.constant}, {"exact", counts.exact}, {"coded", counts.coded}}}};
            report["codecs"][name][tol > 0 ? std::to_string(tol) : "exact"] = f;
            rows.push_back({name, tol, f});
            std::fprintf(stderr, "  %s\n", format_row(rows.back()).c_str());
        }
    }
    report["baselines"]["sampler_cache_bytes"] = sampler_cache_bytes;

    // zfp on the whole array, 3D per frame and 4D, each at the loosest accuracy meeting the bound.
    for (bool four_d : {false, true}) {
        const std::string name = four_d ? "zfp-4D" : "zfp-3D";
        for (double tol : tolerances) {
            const double limit = tol * vmax;
            json best;
            for (double factor = 1.0 / std::sqrt(3.0); factor < 64.0; factor *= std::sqrt(2.0)) {
                const ZfpResult z = zfp_whole(in, four_d, limit * factor);
                const Errors e = measure(in.frames, [&](int k) { return &z.decoded[std::size_t(k) * voxels * 3]; }, vmax);
                if (e.max_rel > tol) break;
                best = {{"ratio", dense_bytes / double(z.bytes)},
                        {"bytes", z.bytes},
                        {"max_rel_error", e.max_rel},
                        {"rms_rel_error", e.rms_rel},
                        {"accuracy", limit * factor},
                        {"encode_mb_s", dense_bytes / 1e6 / z.encode_s},
                        {"decode_frame_gb_s", dense_bytes / z.decode_s / 1e9},
                        {"decode_vs_memcpy", memcpy_s * K / z.decode_s}};  // whole-array decode: no random access
            }
            report["codecs"][name][std::to_string(tol)] = best;
            rows.push_back({name, tol, best});
            std::fprintf(stderr, "  %s\n", format_row(rows.back()).c_str());
        }
    }

    // SZ3 through its Python module, on the same frames.
    if (sz3) {
        const std::string tmp = (std::filesystem::temp_directory_path() / ("loopfield_bench_" + std::to_string(getpid()) + ".npy")).string();
        lf::Sequence seq{in.grid, in.fps, in.frames};
        lf::io::write_npy(tmp, seq);
        std::string cmd = std::string("python3 ") + LOOPFIELD_SZ3_SCRIPT + " --input " + tmp + " --tolerances " +
                          tolerance_list + " --brick " + std::to_string(brick) + " --frames-per-group " +
                          std::to_string(group) + (sz3_units ? "" : " --no-units");
        std::string output;
        if (FILE* p = popen(cmd.c_str(), "r")) {
            char buf[4096];
            for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) output.append(buf, n);
            pclose(p);
        }
        std::filesystem::remove(tmp);
        const json s = json::parse(output, nullptr, false);
        if (s.is_discarded() || s.contains("error")) {
            std::fprintf(stderr, "SZ3 baseline unavailable: %s\n", output.c_str());
        } else {
            for (const char* kind : {"sz3_whole", "sz3_units"})
                for (double tol : tolerances) {
                    std::ostringstream key;
                    key << tol;
                    for (auto it = s[kind].begin(); it != s[kind].end(); ++it)
                        if (std::abs(std::stod(it.key()) - tol) < 1e-12) {
                            json f = it.value();
                            f["decode_vs_memcpy"] = f.value("decode_gb_s", 0.0) / memcpy_gb_s;
                            report["codecs"][std::string(kind == std::string("sz3_whole") ? "SZ3-whole" : "SZ3-units")]
                                  [std::to_string(tol)] = f;
                            rows.push_back({kind == std::string("sz3_whole") ? "SZ3-whole" : "SZ3-units", tol, f});
                        }
                }
        }
    }

    // The table goes to stdout, or to stderr when stdout carries the JSON.
    FILE* table = as_json ? stderr : stdout;
    if (as_json) std::cout << report.dump(2) << "\n" << std::flush;
    std::fprintf(table, "loopfield field benchmark: %s, %d x %d x %d voxels, K = %d (%.1f MB dense float32), brick %d, %d frames/unit\n",
                in.name.c_str(), in.grid.dims.x, in.grid.dims.y, in.grid.dims.z, K, dense_bytes / 1e6, brick, group);
    std::fprintf(table, "baselines in this run: memcpy %.2f GB/s per frame; dense trilinear %.1f ns/sample coherent, %.1f random; "
                "%zu particles x %zu steps timed; Sampler cache %.0f MiB\n",
                memcpy_gb_s, dense_coherent_s / samples * 1e9, dense_random_s / samples * 1e9, particles,
                coherent.times.size() / 2, double(sampler_cache_bytes) / (1 << 20));
    std::fprintf(table, "%-12s %7s %8s %9s %9s %7s %7s %7s %7s %7s %7s %7s %7s %7s\n", "codec", "E", "ratio", "max_err",
                "rms_err", "enc MB/s", "dec GB/s", "vs cpy", "2 thr", "in seq", "player", "play 2t", "coher.", "random");
    for (const Row& r : rows) std::fprintf(table, "%s\n", format_row(r).c_str());
    std::fprintf(table, "(ratio = dense bytes / asset bytes incl. headers; errors relative to max speed, measured; vs cpy = "
                "Field::decode_frame / memcpy speed, 1 thread (2 thr: 2 threads; in seq: frames in order through a Sampler's cache; player, play 2t: frames in order through a FramePlayer, 1 and 2 threads); coher./random = Sampler speed / dense float32 sampling)\n");
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "loopfield_field_bench: %s\n", e.what());
    return 1;
}
