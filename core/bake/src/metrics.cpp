#include "loopfield/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <type_traits>

#include <glm/geometric.hpp>
#include <kiss_fftnd.h>

#include "loopfield/error.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace {

void check_frames(const Grid& grid, const std::vector<const Frame*>& frames, const char* what, std::size_t min_count) {
    grid.validate();
    if (frames.size() < min_count)
        throw Error(std::string("metrics: ") + what + " has " + std::to_string(frames.size()) + " frames, needs at least " +
                    std::to_string(min_count));
    for (std::size_t f = 0; f < frames.size(); ++f) {
        if (!frames[f] || frames[f]->size() != grid.voxel_count())
            throw Error(std::string("metrics: ") + what + " frame " + std::to_string(f) + " does not match the grid (" +
                        describe(grid) + ")");
        validate_frame(grid, *frames[f], std::string("metrics: ") + what + " frame " + std::to_string(f));
    }
}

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

// p99.9 over voxels of the largest per-voxel jump over the steps.
double voxel_peak(const std::vector<const Frame*>& frames, bool periodic) {
    const std::size_t n = frames.front()->size();
    std::vector<double> peak(n, 0.0);
    const std::size_t steps = periodic ? frames.size() : frames.size() - 1;
    for (std::size_t t = 0; t < steps; ++t) {
        const Frame& a = *frames[t];
        const Frame& b = *frames[(t + 1) % frames.size()];
        for (std::size_t v = 0; v < n; ++v) peak[v] = std::max(peak[v], double(glm::length(b[v] - a[v])));
    }
    return percentile(std::move(peak), 0.999);
}

double divergence_rms(const Grid& grid, const std::vector<const Frame*>& frames) {
    const glm::ivec3 d = grid.dims;
    const double h = grid.voxel_size;
    double sum = 0.0;
    // Central differences inside, one-sided at the borders, nothing along an axis of one voxel.
    auto derivative = [&](const Frame& f, int x, int y, int z, int axis) -> double {
        glm::ivec3 p(x, y, z), lo = p, hi = p;
        if (d[axis] < 2) return 0.0;
        lo[axis] = std::max(0, p[axis] - 1);
        hi[axis] = std::min(d[axis] - 1, p[axis] + 1);
        const double a = f[grid.index(lo.x, lo.y, lo.z)][axis];
        const double b = f[grid.index(hi.x, hi.y, hi.z)][axis];
        return (b - a) / (double(hi[axis] - lo[axis]) * h);
    };
    for (const Frame* f : frames)
        for (int z = 0; z < d.z; ++z)
            for (int y = 0; y < d.y; ++y)
                for (int x = 0; x < d.x; ++x) {
                    const double div = derivative(*f, x, y, z, 0) + derivative(*f, x, y, z, 1) + derivative(*f, x, y, z, 2);
                    sum += div * div;
                }
    return std::sqrt(sum / (double(frames.size()) * double(grid.voxel_count())));
}

double ratio(double a, double b) { return b > 0.0 ? a / b : (a > 0.0 ? INFINITY : 1.0); }

// Per-voxel work goes in blocks of a fixed size, each a unit of parallel_for with its own slot
// for partial sums; adding the slots in order keeps every figure independent of the thread count.
constexpr std::size_t kVoxelBlock = 4096;

std::size_t block_count(std::size_t voxels) { return (voxels + kVoxelBlock - 1) / kVoxelBlock; }

// Step prominence over steps first .. first + steps - 1 (step s: frame s -> s + 1, both taken
// modulo the frame count, so a window may wrap): per voxel its largest step magnitude over its
// median one (the mean of the two middle ones for an even count), then the 99th percentile over
// the voxels that move, i.e. whose median step is above 1 % of the 99th percentile of all
// medians. 0 when none moves.
double step_prominence(const std::vector<const Frame*>& frames, std::size_t first, std::size_t steps, int threads) {
    const std::size_t n = frames.front()->size(), count = frames.size();
    constexpr std::size_t block = 256;  // a block's steps stay in cache
    std::vector<double> medians(n), peaks(n);
    detail::parallel_for((n + block - 1) / block, threads, [&](std::size_t b0, std::size_t b1) {
        std::vector<double> sq;  // squared step magnitudes, voxel by voxel (they order as the magnitudes)
        for (std::size_t b = b0; b < b1; ++b) {
            const std::size_t v0 = b * block, v1 = std::min(n, v0 + block);
            sq.resize((v1 - v0) * steps);
            for (std::size_t s = 0; s < steps; ++s) {
                const Frame& a = *frames[(first + s) % count];
                const Frame& c = *frames[(first + s + 1) % count];
                for (std::size_t v = v0; v < v1; ++v) {
                    const glm::dvec3 d = glm::dvec3(c[v]) - glm::dvec3(a[v]);
                    sq[(v - v0) * steps + s] = glm::dot(d, d);
                }
            }
            for (std::size_t v = v0; v < v1; ++v) {
                double* m = sq.data() + (v - v0) * steps;
                const double peak = std::sqrt(*std::max_element(m, m + steps));
                const std::size_t mid = steps / 2;
                std::nth_element(m, m + mid, m + steps);
                const double upper = std::sqrt(m[mid]);
                medians[v] = steps % 2 ? upper : 0.5 * (std::sqrt(*std::max_element(m, m + mid)) + upper);
                peaks[v] = medians[v] > 0.0 ? peak / medians[v] : 0.0;
            }
        }
    });
    const double floor = 0.01 * percentile(medians, 0.99);
    std::vector<double> moving;
    for (std::size_t v = 0; v < n; ++v)
        if (medians[v] > floor) moving.push_back(peaks[v]);
    return moving.empty() ? 0.0 : percentile(std::move(moving), 0.99);
}

// A plain sequence's step prominence: the mean over up to 4 windows of `window` consecutive
// steps (all its steps if it has fewer), spread evenly from its first step to its last.
double windowed_prominence(const std::vector<const Frame*>& frames, std::size_t window, int threads) {
    const std::size_t steps = frames.size() - 1, length = std::min(window, steps);
    const std::size_t windows = std::min<std::size_t>(4, steps - length + 1);
    double sum = 0.0;
    for (std::size_t w = 0; w < windows; ++w) {
        const std::size_t first = windows == 1 ? 0 : w * (steps - length) / (windows - 1);
        sum += step_prominence(frames, first, length, threads);
    }
    return sum / double(windows);
}

// Mean over voxels and frames t of |f(t) - a(t)|^2, a(t) the mean of the `window` (odd) frames
// centred on t: every t, the window wrapping around, when periodic; else only the t whose window
// lies inside the sequence. The window's sum runs along t, one frame in and one out per step.
double detail_energy(const std::vector<const Frame*>& frames, std::size_t window, bool periodic, int threads) {
    const std::size_t n = frames.front()->size(), count = frames.size(), half = window / 2;
    const std::size_t t0 = periodic ? 0 : half, t1 = periodic ? count : count - half;
    // Frame t + offset for an offset in [-half, half], taken modulo the count (the window may be longer).
    auto at = [&](std::size_t t, std::ptrdiff_t offset) -> const Frame& {
        const std::ptrdiff_t c = std::ptrdiff_t(count);
        return *frames[std::size_t(((std::ptrdiff_t(t) + offset) % c + c) % c)];
    };
    std::vector<double> sums(block_count(n), 0.0);
    detail::parallel_for(sums.size(), threads, [&](std::size_t b0, std::size_t b1) {
        std::vector<glm::dvec3> window_sum;
        for (std::size_t b = b0; b < b1; ++b) {
            const std::size_t v0 = b * kVoxelBlock, v1 = std::min(n, v0 + kVoxelBlock);
            window_sum.assign(v1 - v0, glm::dvec3(0.0));
            for (std::ptrdiff_t s = -std::ptrdiff_t(half); s <= std::ptrdiff_t(half); ++s) {
                const Frame& f = at(t0, s);
                for (std::size_t v = v0; v < v1; ++v) window_sum[v - v0] += glm::dvec3(f[v]);
            }
            double sum = 0.0;
            for (std::size_t t = t0; t < t1; ++t) {
                if (t > t0) {
                    const Frame& in = at(t, std::ptrdiff_t(half));
                    const Frame& out = at(t - 1, -std::ptrdiff_t(half));
                    for (std::size_t v = v0; v < v1; ++v) window_sum[v - v0] += glm::dvec3(in[v]) - glm::dvec3(out[v]);
                }
                const Frame& f = *frames[t];
                for (std::size_t v = v0; v < v1; ++v) {
                    const glm::dvec3 d = glm::dvec3(f[v]) - window_sum[v - v0] / double(window);
                    sum += glm::dot(d, d);
                }
            }
            sums[b] = sum;
        }
    });
    double total = 0.0;
    for (double s : sums) total += s;
    return total / (double(t1 - t0) * double(n));
}

// Mean over frames of each frame's spatial energy above half the Nyquist wavenumber: the 3D
// Fourier modes with |k| > 0.25 cycles per voxel (k per axis in (-1/2, 1/2]), summed over the
// three components, as a mean over voxels (Parseval). The FFT is complex, so each transform
// carries two real fields, one as the real and one as the imaginary part: for real fields the
// cross terms cancel between k and -k, and the set |k| > 0.25 holds both.
double high_k_energy(const Grid& grid, const std::vector<const Frame*>& frames, int threads) {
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

    const std::size_t fields = 3 * frames.size(), transforms = (fields + 1) / 2;
    std::vector<double> energy(transforms, 0.0);
    detail::parallel_for(transforms, threads, [&](std::size_t j0, std::size_t j1) {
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
            const Frame& f = *frames[r / 3];
            const int c = int(r % 3);
            double mean = 0.0;
            for (const glm::vec3& v : f) mean += double(v[c]);
            mean /= double(n);
            for (std::size_t v = 0; v < n; ++v) in[v].*part = float(double(f[v][c]) - mean);
        };
        for (std::size_t j = j0; j < j1; ++j) {
            load(2 * j, &kiss_fft_cpx::r);
            load(2 * j + 1, &kiss_fft_cpx::i);
            kiss_fftnd(plan.get(), in.data(), out.data());
            double sum = 0.0;
            for (std::size_t k = 0; k < n; ++k)
                if (high[k]) sum += double(out[k].r) * double(out[k].r) + double(out[k].i) * double(out[k].i);
            energy[j] = sum / (double(n) * double(n));
        }
    });
    double total = 0.0;
    for (double e : energy) total += e;
    return total / double(frames.size());
}

double largest(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

std::vector<double> step_rms(const Grid& grid, const std::vector<const Frame*>& frames, bool periodic) {
    check_frames(grid, frames, "sequence", 2);
    const std::size_t steps = periodic ? frames.size() : frames.size() - 1;
    std::vector<double> out(steps);
    for (std::size_t t = 0; t < steps; ++t) {
        const Frame& a = *frames[t];
        const Frame& b = *frames[(t + 1) % frames.size()];
        double sum = 0.0;
        for (std::size_t v = 0; v < a.size(); ++v) {
            const glm::dvec3 diff = glm::dvec3(b[v]) - glm::dvec3(a[v]);
            sum += glm::dot(diff, diff);
        }
        out[t] = std::sqrt(sum / double(a.size()));
    }
    return out;
}

LoopMetrics measure_loop(const Grid& grid, const std::vector<const Frame*>& loop, const std::vector<const Frame*>& input,
                         bool periodic, int threads) {
    check_frames(grid, loop, "loop", 2);
    check_frames(grid, input, "input", 2);
    const std::size_t n = grid.voxel_count();
    LoopMetrics m;

    const std::vector<double> out_steps = step_rms(grid, loop, periodic);
    const auto worst = std::max_element(out_steps.begin(), out_steps.end());
    m.worst_step = int(worst - out_steps.begin());
    const std::vector<double> in_steps = step_rms(grid, input, false);
    m.input_step_rms_median = median(in_steps);
    m.seam_ratio = ratio(*worst, m.input_step_rms_median);
    m.voxel_peak_ratio = ratio(voxel_peak(loop, periodic), voxel_peak(input, false));

    // The input's temporal mean m(x), the reference of the fluctuation energy.
    std::vector<glm::dvec3> mean(n, glm::dvec3(0.0));
    for (const Frame* f : input)
        for (std::size_t v = 0; v < n; ++v) mean[v] += glm::dvec3((*f)[v]);
    for (glm::dvec3& v : mean) v /= double(input.size());

    auto energies = [&](const Frame& f, double& total, double& fluctuation) {
        total = fluctuation = 0.0;
        for (std::size_t v = 0; v < n; ++v) {
            const glm::dvec3 u(f[v]);
            total += glm::dot(u, u);
            fluctuation += glm::dot(u - mean[v], u - mean[v]);
        }
        total /= double(n);
        fluctuation /= double(n);
    };
    double in_total = 0.0, in_fluct = 0.0;
    for (const Frame* f : input) {
        double t = 0.0, fl = 0.0;
        energies(*f, t, fl);
        in_total += t / double(input.size());
        in_fluct += fl / double(input.size());
    }
    double out_total = 0.0, out_fluct = 0.0, out_fluct_worst = INFINITY;
    for (const Frame* f : loop) {
        double t = 0.0, fl = 0.0;
        energies(*f, t, fl);
        out_total += t / double(loop.size());
        out_fluct += fl / double(loop.size());
        out_fluct_worst = std::min(out_fluct_worst, fl);
    }
    m.energy_retention = ratio(out_total, in_total);
    m.fluctuation_retention = ratio(out_fluct, in_fluct);
    m.fluctuation_retention_worst = ratio(out_fluct_worst, in_fluct);
    m.divergence_ratio = ratio(divergence_rms(grid, loop), divergence_rms(grid, input));

    // The second list. A non-periodic loop takes exactly the input's definitions.
    m.input_step_rms_max = largest(in_steps);
    m.seam_excess = ratio(*worst, m.input_step_rms_max);

    const std::size_t K = loop.size();
    const double out_prominence =
        periodic ? step_prominence(loop, 0, K, threads) : windowed_prominence(loop, K, threads);
    m.step_prominence = ratio(out_prominence, windowed_prominence(input, K, threads));

    std::size_t window = std::min<std::size_t>(9, periodic ? input.size() : std::min(input.size(), K));
    if (window % 2 == 0) --window;
    m.detail = ratio(detail_energy(loop, window, periodic, threads), detail_energy(input, window, false, threads));

    m.high_k = ratio(high_k_energy(grid, loop, threads), high_k_energy(grid, input, threads));
    return m;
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

}  // namespace loopfield
