#include "loopfield/metrics.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"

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
                         bool periodic) {
    check_frames(grid, loop, "loop", 2);
    check_frames(grid, input, "input", 2);
    const std::size_t n = grid.voxel_count();
    LoopMetrics m;

    const std::vector<double> out_steps = step_rms(grid, loop, periodic);
    const auto worst = std::max_element(out_steps.begin(), out_steps.end());
    m.worst_step = int(worst - out_steps.begin());
    m.input_step_rms_median = median(step_rms(grid, input, false));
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
