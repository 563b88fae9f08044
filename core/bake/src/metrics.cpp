#include "loopfield/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <type_traits>

#include <glm/geometric.hpp>
#include <kiss_fftnd.h>

#include "central_difference.hpp"
#include "loopfield/error.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace {

// Frames held by the caller, as a source that hands them out uncopied (Measured checks them).
class PointerSource final : public FrameSource {
public:
    PointerSource(const Grid& grid, const std::vector<const Frame*>& frames) : grid_(grid), frames_(frames) {}
    const Grid& grid() const override { return grid_; }
    double fps() const override { return 24.0; }
    int frame_count() const override { return int(frames_.size()); }
    std::shared_ptr<const Frame> load(int index) override {
        return std::shared_ptr<const Frame>(std::shared_ptr<const Frame>(), frames_.at(std::size_t(index)));
    }

private:
    const Grid& grid_;
    const std::vector<const Frame*>& frames_;
};

// One sequence being measured. Each measure streams it: its frames are loaded as they are needed
// (some several times over), and each is checked, its size and that it is finite, when first loaded.
class Measured {
public:
    Measured(FrameSource& source, const char* what) : source_(source), what_(what) {
        source.grid().validate();
        if (source.frame_count() < 2)
            throw Error(std::string("metrics: ") + what + " has " + std::to_string(source.frame_count()) +
                        " frames, needs at least 2");
        checked_.assign(std::size_t(source.frame_count()), false);
    }
    const Grid& grid() const { return source_.grid(); }
    std::size_t size() const { return checked_.size(); }
    std::size_t voxels() const { return grid().voxel_count(); }

    std::shared_ptr<const Frame> load(std::size_t index) {
        std::shared_ptr<const Frame> frame = source_.load(int(index));
        if (!checked_[index]) {
            const std::string name = std::string("metrics: ") + what_ + " frame " + std::to_string(index);
            if (!frame || frame->size() != voxels())
                throw Error(name + " does not match the grid (" + describe(grid()) + ")");
            validate_frame(grid(), *frame, name);
            checked_[index] = true;
        }
        return frame;
    }

private:
    FrameSource& source_;
    const char* what_;
    std::vector<bool> checked_;
};

double median(std::vector<double> v) {
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    if (v.size() % 2) return v[mid];
    const double upper = v[mid];
    return 0.5 * (*std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid)) + upper);
}

// Nearest-rank percentile, p in (0, 1].
double percentile(std::vector<double> v, double p) {
    const std::size_t rank = std::size_t(std::ceil(p * double(v.size())));
    const std::size_t k = std::min(v.size() - 1, rank == 0 ? 0 : rank - 1);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

// One pass over a sequence's steps t -> t+1 (and K-1 -> 0 if periodic), each frame loaded once
// (a periodic sequence's first twice): the RMS_x of each step and, if `peaks`, p99.9 over voxels of
// each voxel's largest step. `each` sees every frame once, in order.
struct Steps {
    std::vector<double> rms;
    double voxel_peak = 0.0;
};
Steps step_pass(Measured& frames, bool periodic, bool peaks, const std::function<void(const Frame&)>& each = {}) {
    const std::size_t n = frames.voxels(), count = frames.size(), steps = periodic ? count : count - 1;
    std::vector<double> peak(peaks ? n : 0, 0.0);
    Steps out;
    out.rms.resize(steps);
    std::shared_ptr<const Frame> previous = frames.load(0);
    if (each) each(*previous);
    for (std::size_t t = 0; t < steps; ++t) {
        const std::size_t next_index = (t + 1) % count;
        std::shared_ptr<const Frame> next = frames.load(next_index);
        if (each && next_index != 0) each(*next);
        const Frame& a = *previous;
        const Frame& b = *next;
        double sum = 0.0;
        for (std::size_t v = 0; v < n; ++v) {
            const glm::dvec3 diff = glm::dvec3(b[v]) - glm::dvec3(a[v]);
            sum += glm::dot(diff, diff);
        }
        if (peaks)
            for (std::size_t v = 0; v < n; ++v) peak[v] = std::max(peak[v], double(glm::length(b[v] - a[v])));
        out.rms[t] = std::sqrt(sum / double(n));
        previous = std::move(next);
    }
    if (peaks) out.voxel_peak = percentile(std::move(peak), 0.999);
    return out;
}

// Squared divergence summed over voxels, apart for the outermost layer (voxels on a face of the
// grid) and the interior (all others), and the voxel counts of each.
struct DivergenceSums {
    double interior = 0.0, faces = 0.0;
    std::size_t interior_voxels = 0, face_voxels = 0;
    double all() const { return interior + faces; }
};

// Adds a frame's squared divergence (central_difference.hpp).
void add_divergence(const Grid& grid, const Frame& f, DivergenceSums& sums) {
    const glm::ivec3 d = grid.dims;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const double div = detail::central_divergence(grid, f, x, y, z);
                // An axis of one voxel takes no derivative and has no faces (as the projection has it).
                const bool face = (d.x > 1 && (x == 0 || x == d.x - 1)) || (d.y > 1 && (y == 0 || y == d.y - 1)) ||
                                  (d.z > 1 && (z == 0 || z == d.z - 1));
                (face ? sums.faces : sums.interior) += div * div;
                ++(face ? sums.face_voxels : sums.interior_voxels);
            }
}

double ratio(double a, double b) { return b > 0.0 ? a / b : (a > 0.0 ? INFINITY : 1.0); }

// Per-voxel work goes in blocks of a fixed size, each with its own slot for partial sums; adding
// the slots in order keeps every figure independent of the thread count.
constexpr std::size_t kVoxelBlock = 4096;

std::size_t block_count(std::size_t voxels) { return (voxels + kVoxelBlock - 1) / kVoxelBlock; }

// The step prominence holds every step of a voxel at once; voxels go in chunks of at most this
// many bytes of steps, each chunk reading the window's frames again.
constexpr std::size_t kProminenceBytes = std::size_t(256) << 20;

// Step prominence over steps first .. first + steps - 1 (step s: frame s -> s + 1, both taken
// modulo the frame count, so a window may wrap): per voxel its largest step magnitude over its
// median one (the mean of the two middle ones for an even count), then the 99th percentile over
// the voxels that move, i.e. whose median step is above 1 % of the 99th percentile of all
// medians. 0 when none moves.
double step_prominence(Measured& frames, std::size_t first, std::size_t steps, detail::ThreadPool& pool) {
    const std::size_t n = frames.voxels(), count = frames.size();
    constexpr std::size_t block = 256;  // a block's steps stay in cache
    const std::size_t chunk = std::min(n, std::max(block, kProminenceBytes / (steps * sizeof(double)) / block * block));
    std::vector<double> medians(n), peaks(n);
    std::vector<double> sq(chunk * steps);  // squared step magnitudes, voxel by voxel (they order as the magnitudes)
    for (std::size_t c0 = 0; c0 < n; c0 += chunk) {
        const std::size_t c1 = std::min(n, c0 + chunk), blocks = (c1 - c0 + block - 1) / block;
        auto voxels_of = [&](std::size_t b) { return std::make_pair(c0 + b * block, std::min(c1, c0 + (b + 1) * block)); };
        std::shared_ptr<const Frame> a = frames.load(first % count);
        for (std::size_t s = 0; s < steps; ++s) {
            std::shared_ptr<const Frame> c = frames.load((first + s + 1) % count);
            pool.for_chunks(blocks, [&](std::size_t b0, std::size_t b1) {
                const auto [v0, v1] = std::make_pair(voxels_of(b0).first, voxels_of(b1 - 1).second);
                for (std::size_t v = v0; v < v1; ++v) {
                    const glm::dvec3 d = glm::dvec3((*c)[v]) - glm::dvec3((*a)[v]);
                    sq[(v - c0) * steps + s] = glm::dot(d, d);
                }
            });
            a = std::move(c);
        }
        pool.for_chunks(blocks, [&](std::size_t b0, std::size_t b1) {
            for (std::size_t v = voxels_of(b0).first; v < voxels_of(b1 - 1).second; ++v) {
                double* m = sq.data() + (v - c0) * steps;
                const double peak = std::sqrt(*std::max_element(m, m + steps));
                const std::size_t mid = steps / 2;
                std::nth_element(m, m + mid, m + steps);
                const double upper = std::sqrt(m[mid]);
                medians[v] = steps % 2 ? upper : 0.5 * (std::sqrt(*std::max_element(m, m + mid)) + upper);
                peaks[v] = medians[v] > 0.0 ? peak / medians[v] : 0.0;
            }
        });
    }
    const double floor = 0.01 * percentile(medians, 0.99);
    std::vector<double> moving;
    for (std::size_t v = 0; v < n; ++v)
        if (medians[v] > floor) moving.push_back(peaks[v]);
    return moving.empty() ? 0.0 : percentile(std::move(moving), 0.99);
}

// A plain sequence's step prominence: the mean over up to 4 windows of `window` consecutive
// steps (all its steps if it has fewer), spread evenly from its first step to its last.
double windowed_prominence(Measured& frames, std::size_t window, detail::ThreadPool& pool) {
    const std::size_t steps = frames.size() - 1, length = std::min(window, steps);
    const std::size_t windows = std::min<std::size_t>(4, steps - length + 1);
    double sum = 0.0;
    for (std::size_t w = 0; w < windows; ++w) {
        const std::size_t first = windows == 1 ? 0 : w * (steps - length) / (windows - 1);
        sum += step_prominence(frames, first, length, pool);
    }
    return sum / double(windows);
}

// Mean over voxels and frames t of |f(t) - a(t)|^2, a(t) the mean of the `window` (odd) frames
// centred on t: every t, the window wrapping around, when periodic; else only the t whose window
// lies inside the sequence. The window's sum runs along t, one frame in and one out per step.
double detail_energy(Measured& frames, std::size_t window, bool periodic, detail::ThreadPool& pool) {
    const std::size_t n = frames.voxels(), count = frames.size(), half = window / 2;
    const std::size_t t0 = periodic ? 0 : half, t1 = periodic ? count : count - half;
    // Frame t + offset for an offset in [-half, half], taken modulo the count (the window may be longer).
    auto at = [&](std::size_t t, std::ptrdiff_t offset) {
        const std::ptrdiff_t c = std::ptrdiff_t(count);
        return frames.load(std::size_t(((std::ptrdiff_t(t) + offset) % c + c) % c));
    };
    auto for_blocks = [&](const auto& body) {
        pool.for_chunks(block_count(n), [&](std::size_t b0, std::size_t b1) {
            for (std::size_t b = b0; b < b1; ++b) body(b, b * kVoxelBlock, std::min(n, (b + 1) * kVoxelBlock));
        });
    };
    std::vector<glm::dvec3> window_sum(n, glm::dvec3(0.0));
    for (std::ptrdiff_t s = -std::ptrdiff_t(half); s <= std::ptrdiff_t(half); ++s) {
        const std::shared_ptr<const Frame> f = at(t0, s);
        for_blocks([&](std::size_t, std::size_t v0, std::size_t v1) {
            for (std::size_t v = v0; v < v1; ++v) window_sum[v] += glm::dvec3((*f)[v]);
        });
    }
    std::vector<double> sums(block_count(n), 0.0);
    for (std::size_t t = t0; t < t1; ++t) {
        std::shared_ptr<const Frame> in, out;
        if (t > t0) {
            in = at(t, std::ptrdiff_t(half));
            out = at(t - 1, -std::ptrdiff_t(half));
        }
        const std::shared_ptr<const Frame> f = frames.load(t);
        for_blocks([&](std::size_t b, std::size_t v0, std::size_t v1) {
            if (in)
                for (std::size_t v = v0; v < v1; ++v) window_sum[v] += glm::dvec3((*in)[v]) - glm::dvec3((*out)[v]);
            double sum = sums[b];
            for (std::size_t v = v0; v < v1; ++v) {
                const glm::dvec3 d = glm::dvec3((*f)[v]) - window_sum[v] / double(window);
                sum += glm::dot(d, d);
            }
            sums[b] = sum;
        });
    }
    double total = 0.0;
    for (double s : sums) total += s;
    return total / (double(t1 - t0) * double(n));
}

// Mean over frames of each frame's spatial energy above half the Nyquist wavenumber: the 3D
// Fourier modes with |k| > 0.25 cycles per voxel (k per axis in (-1/2, 1/2]), summed over the
// three components, as a mean over voxels (Parseval). The FFT is complex, so each transform
// carries two real fields, one as the real and one as the imaginary part: for real fields the
// cross terms cancel between k and -k, and the set |k| > 0.25 holds both. Frames are loaded a
// batch at a time, two per thread (six fields: three whole transforms).
double high_k_energy(Measured& frames, detail::ThreadPool& pool) {
    const Grid& grid = frames.grid();
    const std::size_t n = grid.voxel_count();
    // kissfft's dims run slowest first; axes of one voxel add nothing and are left out.
    std::vector<int> dims;
    for (int axis = 2; axis >= 0; --axis)
        if (grid.dims[axis] > 1) dims.push_back(grid.dims[axis]);
    if (dims.empty()) return 0.0;  // one voxel: only k = 0

    std::vector<unsigned char> high(n);
    auto wavenumber = [](int i, int size) { return double(2 * i <= size ? i : i - size) / double(size); };
    for (int z = 0; z < grid.dims.z; ++z)
        for (int y = 0; y < grid.dims.y; ++y)
            for (int x = 0; x < grid.dims.x; ++x) {
                const glm::dvec3 k(wavenumber(x, grid.dims.x), wavenumber(y, grid.dims.y), wavenumber(z, grid.dims.z));
                high[grid.index(x, y, z)] = glm::dot(k, k) > 0.0625;
            }

    const std::size_t count = frames.size(), fields = 3 * count, transforms = (fields + 1) / 2;
    const std::size_t batch = 2 * std::size_t(pool.threads());
    std::vector<double> energy(transforms, 0.0);
    std::vector<std::shared_ptr<const Frame>> loaded;
    for (std::size_t f0 = 0; f0 < count; f0 += batch) {
        const std::size_t f1 = std::min(count, f0 + batch);
        loaded.clear();
        for (std::size_t f = f0; f < f1; ++f) loaded.push_back(frames.load(f));
        const std::size_t j0 = 3 * f0 / 2, j1 = f1 == count ? transforms : 3 * f1 / 2;
        pool.for_chunks(j1 - j0, [&](std::size_t a, std::size_t b) {
            // A plan holds its own scratch, so each thread has one.
            const std::unique_ptr<std::remove_pointer_t<kiss_fftnd_cfg>, void (*)(void*)> plan(
                kiss_fftnd_alloc(dims.data(), int(dims.size()), 0, nullptr, nullptr), std::free);
            if (!plan) throw Error("metrics: cannot allocate an FFT of " + describe(grid));
            std::vector<kiss_fft_cpx> in(n), out(n);
            // Field r is component r % 3 of frame r / 3, less its spatial mean (k = 0 is never counted;
            // removing it keeps the float transform's rounding to the scale of what is).
            auto load = [&](std::size_t r, float kiss_fft_cpx::*part) {
                if (r >= fields) {
                    for (kiss_fft_cpx& c : in) c.*part = 0.0f;
                    return;
                }
                const Frame& f = *loaded[r / 3 - f0];
                const int c = int(r % 3);
                double mean = 0.0;
                for (const glm::vec3& v : f) mean += double(v[c]);
                mean /= double(n);
                for (std::size_t v = 0; v < n; ++v) in[v].*part = float(double(f[v][c]) - mean);
            };
            for (std::size_t j = j0 + a; j < j0 + b; ++j) {
                load(2 * j, &kiss_fft_cpx::r);
                load(2 * j + 1, &kiss_fft_cpx::i);
                kiss_fftnd(plan.get(), in.data(), out.data());
                double sum = 0.0;
                for (std::size_t k = 0; k < n; ++k)
                    if (high[k]) sum += double(out[k].r) * double(out[k].r) + double(out[k].i) * double(out[k].i);
                energy[j] = sum / (double(n) * double(n));
            }
        });
    }
    double total = 0.0;
    for (double e : energy) total += e;
    return total / double(count);
}

double largest(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

std::vector<double> step_rms(FrameSource& frames, bool periodic) {
    Measured sequence(frames, "sequence");
    return step_pass(sequence, periodic, false).rms;
}

std::vector<double> step_rms(const Grid& grid, const std::vector<const Frame*>& frames, bool periodic) {
    PointerSource source(grid, frames);
    return step_rms(source, periodic);
}

LoopMetrics measure_loop(FrameSource& loop_source, FrameSource& input_source, bool periodic, int threads,
                         const std::function<void(int done, int total)>& progress) {
    Measured loop(loop_source, "loop"), input(input_source, "input");
    if (input.grid().dims != loop.grid().dims)
        throw Error("metrics: the input's grid (" + describe(input.grid()) + ") has other dimensions than the loop's (" +
                    describe(loop.grid()) + ")");
    const Grid& grid = loop.grid();
    const std::size_t n = grid.voxel_count();
    detail::ThreadPool pool(threads);
    LoopMetrics m;
    constexpr int kStages = 9;  // the passes below, for `progress`
    int stages_done = 0;
    auto stage_done = [&] {
        if (progress) progress(++stages_done, kStages);
    };

    // The first passes: steps, per-voxel peaks and divergence of both, and the input's temporal
    // mean m(x), the reference of the fluctuation energy.
    DivergenceSums loop_divergence, input_divergence;
    const Steps out_steps = step_pass(loop, periodic, true, [&](const Frame& f) { add_divergence(grid, f, loop_divergence); });
    stage_done();
    std::vector<glm::dvec3> mean(n, glm::dvec3(0.0));
    const Steps in_steps = step_pass(input, false, true, [&](const Frame& f) {
        add_divergence(grid, f, input_divergence);
        for (std::size_t v = 0; v < n; ++v) mean[v] += glm::dvec3(f[v]);
    });
    for (glm::dvec3& v : mean) v /= double(input.size());
    stage_done();

    const auto worst = std::max_element(out_steps.rms.begin(), out_steps.rms.end());
    m.worst_step = int(worst - out_steps.rms.begin());
    m.input_step_rms_median = median(in_steps.rms);
    m.seam_ratio = ratio(*worst, m.input_step_rms_median);
    m.voxel_peak_ratio = ratio(out_steps.voxel_peak, in_steps.voxel_peak);

    // Mean |f|^2 and |f - m|^2 over the frames, and the lowest frame's |f - m|^2.
    struct Energies {
        double total = 0.0, fluctuation = 0.0, fluctuation_worst = INFINITY;
    };
    auto energies = [&](Measured& frames) {
        Energies e;
        const double count = double(frames.size());
        for (std::size_t t = 0; t < frames.size(); ++t) {
            const std::shared_ptr<const Frame> f = frames.load(t);
            double total = 0.0, fluctuation = 0.0;
            for (std::size_t v = 0; v < n; ++v) {
                const glm::dvec3 u((*f)[v]);
                total += glm::dot(u, u);
                fluctuation += glm::dot(u - mean[v], u - mean[v]);
            }
            total /= double(n);
            fluctuation /= double(n);
            e.total += total / count;
            e.fluctuation += fluctuation / count;
            e.fluctuation_worst = std::min(e.fluctuation_worst, fluctuation);
        }
        return e;
    };
    const Energies in_energy = energies(input), out_energy = energies(loop);
    stage_done();
    m.energy_retention = ratio(out_energy.total, in_energy.total);
    m.fluctuation_retention = ratio(out_energy.fluctuation, in_energy.fluctuation);
    m.fluctuation_retention_worst = ratio(out_energy.fluctuation_worst, in_energy.fluctuation);
    // RMS over the voxels counted; each sequence's voxels were counted once per frame.
    auto rms = [](double sum, std::size_t count) { return count ? std::sqrt(sum / double(count)) : 0.0; };
    const DivergenceSums& lo = loop_divergence;
    const DivergenceSums& in = input_divergence;
    m.divergence_ratio = ratio(rms(lo.all(), lo.interior_voxels + lo.face_voxels), rms(in.all(), in.interior_voxels + in.face_voxels));
    m.divergence_interior_ratio = ratio(rms(lo.interior, lo.interior_voxels), rms(in.interior, in.interior_voxels));
    m.divergence_faces_ratio = ratio(rms(lo.faces, lo.face_voxels), rms(in.faces, in.face_voxels));

    // The second list. A non-periodic loop takes exactly the input's definitions.
    m.input_step_rms_max = largest(in_steps.rms);
    m.seam_excess = ratio(*worst, m.input_step_rms_max);

    const std::size_t K = loop.size();
    const double out_prominence = periodic ? step_prominence(loop, 0, K, pool) : windowed_prominence(loop, K, pool);
    stage_done();
    m.step_prominence = ratio(out_prominence, windowed_prominence(input, K, pool));
    stage_done();

    std::size_t window = std::min<std::size_t>(9, periodic ? input.size() : std::min(input.size(), K));
    if (window % 2 == 0) --window;
    const double out_detail = detail_energy(loop, window, periodic, pool);
    stage_done();
    m.detail = ratio(out_detail, detail_energy(input, window, false, pool));
    stage_done();

    const double out_high_k = high_k_energy(loop, pool);
    stage_done();
    m.high_k = ratio(out_high_k, high_k_energy(input, pool));
    stage_done();
    return m;
}

LoopMetrics measure_loop(const Grid& grid, const std::vector<const Frame*>& loop, const std::vector<const Frame*>& input,
                         bool periodic, int threads) {
    PointerSource loop_source(grid, loop), input_source(grid, input);
    return measure_loop(loop_source, input_source, periodic, threads);
}

std::vector<const Frame*> frame_pointers(const Sequence& sequence, int first, int count) {
    if (count < 0) count = sequence.frame_count() - first;
    if (first < 0 || count < 0 || first + count > sequence.frame_count())
        throw Error("metrics: frames [" + std::to_string(first) + ", " + std::to_string(first + count) +
                    ") are not inside the sequence's " + std::to_string(sequence.frame_count()));
    std::vector<const Frame*> out;
    for (int f = first; f < first + count; ++f) out.push_back(&sequence.frames[std::size_t(f)]);
    return out;
}

LoopMetrics measure_loop_from(FrameSource& loop, FrameSource& input, int start, int count, bool periodic) {
    if (loop.grid() != input.grid())
        throw Error("metrics: the loop's grid (" + describe(loop.grid()) + ") differs from the input's (" +
                    describe(input.grid()) + ")");
    FrameRange used(input, start, count > 0 ? count : input.frame_count() - start);
    return measure_loop(loop, used, periodic);
}

}  // namespace loopfield
