#include "loopfield/choose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace {

constexpr int max_samples_per_block = 512;
constexpr int speed_points_per_interval = 8;

bool is_staggered(const BakeOptions& o) { return o.schedule.kind == ScheduleKind::staggered; }

// A regular lattice of at most max_samples_per_block voxels inside a block, and the number of
// block voxels each stands for.
struct BlockSamples {
    std::vector<std::size_t> voxels;
    double weight = 0.0;
};

BlockSamples sample_block(const Grid& grid, const Block& block) {
    BlockSamples s;
    if (block.empty()) return s;
    const int stride = std::max(1, int(std::ceil(std::cbrt(double(block.voxel_count()) / max_samples_per_block))));
    for (int z = block.begin.z + (block.end.z - block.begin.z - 1) % stride / 2; z < block.end.z; z += stride)
        for (int y = block.begin.y + (block.end.y - block.begin.y - 1) % stride / 2; y < block.end.y; y += stride)
            for (int x = block.begin.x + (block.end.x - block.begin.x - 1) % stride / 2; x < block.end.x; x += stride)
                s.voxels.push_back(grid.index(x, y, z));
    s.weight = double(block.voxel_count()) / double(s.voxels.size());
    return s;
}

// The voxels within one voxel of the voxel nearest a point (clamped to the grid).
std::vector<std::size_t> neighbourhood(const Grid& grid, const glm::dvec3& p) {
    const glm::dvec3 u = grid.continuous_index(p);
    glm::ivec3 c;
    for (int a = 0; a < 3; ++a) c[a] = int(std::clamp(std::floor(u[a] + 0.5), 0.0, double(grid.dims[a] - 1)));
    std::vector<std::size_t> out;
    for (int z = std::max(0, c.z - 1); z <= std::min(grid.dims.z - 1, c.z + 1); ++z)
        for (int y = std::max(0, c.y - 1); y <= std::min(grid.dims.y - 1, c.y + 1); ++y)
            for (int x = std::max(0, c.x - 1); x <= std::min(grid.dims.x - 1, c.x + 1); ++x)
                out.push_back(grid.index(x, y, z));
    return out;
}

// Linear interpolation of `values` given at equal steps of [0, 1].
double interpolate(const std::vector<double>& values, double u) {
    if (values.size() == 1) return values[0];
    const double x = std::clamp(u, 0.0, 1.0) * double(values.size() - 1);
    const std::size_t i = std::min(values.size() - 2, std::size_t(x));
    return values[i] + (x - double(i)) * (values[i + 1] - values[i]);
}

// What one pass over the input keeps: each block's samples in every frame, and the velocity
// summed over frames around points along the line.
struct Analysis {
    std::vector<BlockSamples> blocks;
    std::vector<std::vector<glm::vec3>> samples;  // [frame][all blocks' samples, block after block]
    std::vector<std::size_t> first_sample;        // per block, its first index in a frame's samples
    std::vector<glm::dvec3> line_velocity_sum;    // per line point (equal arc length), summed over frames
    std::vector<std::vector<std::size_t>> line_voxels;
};

Analysis analyse(FrameSource& input, const std::vector<Block>& blocks, const FlowLine* line, int n,
                 const BakeControl& control, int threads) {
    const Grid& grid = input.grid();
    Analysis a;
    std::size_t total = 0;
    for (const Block& b : blocks) {
        a.first_sample.push_back(total);
        a.blocks.push_back(sample_block(grid, b));
        total += a.blocks.back().voxels.size();
    }
    if (line) {
        const int points = n > 1 ? speed_points_per_interval * (n - 1) + 1 : 2;
        for (const glm::dvec3& p : points_along(*line, points)) a.line_voxels.push_back(neighbourhood(grid, p));
        a.line_velocity_sum.assign(a.line_voxels.size(), glm::dvec3(0.0));
    }
    const int frames = input.frame_count();
    a.samples.resize(std::size_t(frames));
    for (int f = 0; f < frames; ++f) {
        if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
        const std::shared_ptr<const Frame> frame = input.load(f);
        validate_frame(grid, *frame, "input frame " + std::to_string(f));
        std::vector<glm::vec3>& out = a.samples[std::size_t(f)];
        out.resize(total);
        detail::parallel_for(blocks.size(), threads, [&](std::size_t b0, std::size_t b1) {
            for (std::size_t b = b0; b < b1; ++b)
                for (std::size_t k = 0; k < a.blocks[b].voxels.size(); ++k)
                    out[a.first_sample[b] + k] = (*frame)[a.blocks[b].voxels[k]];
        });
        for (std::size_t p = 0; p < a.line_voxels.size(); ++p) {
            glm::dvec3 sum(0.0);
            for (std::size_t v : a.line_voxels[p]) sum += glm::dvec3((*frame)[v]);
            a.line_velocity_sum[p] += sum / double(a.line_voxels[p].size());
        }
        if (control.progress) control.progress(f + 1, frames);
    }
    return a;
}

// Travel time along the line from its start, in frames, at each line point of the analysis.
std::vector<double> travel_times(const Analysis& a, double line_length, int frames, double fps) {
    std::vector<double> speed;
    for (const glm::dvec3& sum : a.line_velocity_sum) speed.push_back(glm::length(sum / double(frames)));
    std::vector<double> sorted = speed;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2), sorted.end());
    const double floor_speed = 0.1 * sorted[sorted.size() / 2];
    if (!(floor_speed > 0.0))
        throw Error("phase flow: the input's time-averaged velocity along the flow line is zero at most of its points; "
                    "there is no travel time to follow (use --phase linear)");
    const double ds = line_length / double(speed.size() - 1);
    std::vector<double> times(speed.size(), 0.0);
    for (std::size_t p = 1; p < speed.size(); ++p) {
        const double slowness_before = 1.0 / std::max(speed[p - 1], floor_speed);
        const double slowness_after = 1.0 / std::max(speed[p], floor_speed);
        times[p] = times[p - 1] + ds * 0.5 * (slowness_before + slowness_after) * fps;
    }
    return times;
}

// The staggered blocks' times at arc fractions `positions` (empty: equal spacing).
std::vector<double> block_times_at(const std::vector<double>& line_times, int n, const std::vector<double>& positions) {
    std::vector<double> times(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        const double u = !positions.empty() ? positions[std::size_t(i)] : n > 1 ? double(i) / double(n - 1) : 0.5;
        times[std::size_t(i)] = interpolate(line_times, u);
    }
    const double first = times[0];
    for (double& t : times) t = std::max(0.0, t - first);  // block 0 at time 0
    return times;
}

// Block i's mismatch between frames a and b, summed over its voxels (estimated from its samples).
double block_distance(const Analysis& an, std::size_t block, int a, int b) {
    const BlockSamples& s = an.blocks[block];
    const glm::vec3* fa = an.samples[std::size_t(a)].data() + an.first_sample[block];
    const glm::vec3* fb = an.samples[std::size_t(b)].data() + an.first_sample[block];
    double sum = 0.0;
    for (std::size_t k = 0; k < s.voxels.size(); ++k) {
        const glm::vec3 d = fa[k] - fb[k];
        sum += double(glm::dot(d, d));
    }
    return sum * s.weight;
}

// Frames of the seam (the window the mismatch averages over) at loop length K.
int seam_frames(const ScheduleOptions& s, int loop) {
    ScheduleOptions at = s;
    at.loop = loop;
    switch (s.kind) {
        case ScheduleKind::simple: return 1;
        case ScheduleKind::crossfade: return s.blend > 0 ? s.blend : std::max(1, loop / 2);
        case ScheduleKind::staggered: return std::max(1, at.seam_blend_frames());
    }
    return 1;
}

// The blocks' phases at (start, K), or empty when the plan would need more frames than there are.
std::vector<int> phases_if_fit(const BakeOptions& o, int start, int loop, int frames) {
    BakeOptions at = o;
    at.schedule.start = start;
    at.schedule.loop = loop;
    at.search = {};
    const int blocks = is_staggered(o) ? o.blocks : 1;
    try {
        at = fit_to_input(at, frames);
        const Schedule schedule(at.schedule, is_staggered(o) ? blocks : 0);
        if (schedule.required_frames() > frames) return {};
        std::vector<int> phases(std::size_t(blocks), 0);
        if (is_staggered(o))
            for (int i = 0; i < blocks; ++i) phases[std::size_t(i)] = schedule.phase(i);
        return phases;
    } catch (const Error&) {
        return {};  // does not fit, or K out of range for the options: not a candidate
    }
}

// Per block, its mismatch at (start, K) for the given phases.
std::vector<double> block_mismatch(const Analysis& an, const BakeOptions& o, int start, int loop,
                                   const std::vector<int>& phases) {
    const int window = seam_frames(o.schedule, loop);
    const int last = int(an.samples.size()) - 1;
    std::vector<double> m(an.blocks.size(), 0.0);
    for (std::size_t i = 0; i < an.blocks.size(); ++i) {
        if (an.blocks[i].voxels.empty()) continue;
        const int first = start + phases[i];
        // Without a seam blend the frame K after the instant is one past what the plan reads; at
        // the input's end the pair one frame earlier stands for it.
        for (int l = 0; l < window; ++l) {
            const int a = std::max(0, std::min(first + l, last - loop));
            m[i] += block_distance(an, i, a, a + loop);
        }
        m[i] /= double(window);
    }
    return m;
}

// Arc fractions of n blocks at the quantiles of density 1 + m / mean m, m given per evenly placed block.
std::vector<double> adaptive_positions(const std::vector<double>& mismatch_per_voxel) {
    const std::size_t n = mismatch_per_voxel.size();
    if (n < 2) return {0.5};
    double mean = 0.0;
    for (double m : mismatch_per_voxel) mean += m / double(n);
    std::vector<double> density(n, 1.0);
    if (mean > 0.0)
        for (std::size_t i = 0; i < n; ++i) density[i] = 1.0 + mismatch_per_voxel[i] / mean;
    // Piecewise-constant density per interval (the mean of its ends): the CDF is piecewise linear.
    std::vector<double> cdf(n, 0.0);
    for (std::size_t i = 1; i < n; ++i) cdf[i] = cdf[i - 1] + 0.5 * (density[i - 1] + density[i]);
    std::vector<double> positions(n);
    std::size_t interval = 0;
    for (std::size_t j = 0; j < n; ++j) {
        const double target = cdf.back() * double(j) / double(n - 1);
        while (interval + 2 < n && cdf[interval + 1] < target) ++interval;
        const double f = std::clamp((target - cdf[interval]) / (cdf[interval + 1] - cdf[interval]), 0.0, 1.0);
        positions[j] = (double(interval) + f) / double(n - 1);
    }
    positions.front() = 0.0;
    positions.back() = 1.0;
    for (std::size_t j = 1; j < n; ++j) positions[j] = std::max(positions[j], positions[j - 1]);
    return positions;
}

}  // namespace

Choice choose(FrameSource& input, const BakeOptions& requested, const BakeControl& control) {
    Choice c;
    c.options = requested;
    BakeOptions& o = c.options;
    const bool staggered = is_staggered(o);
    const bool flow = staggered && o.phase == Phase::flow;
    const bool adaptive = staggered && o.placement == Placement::adaptive;
    const bool auto_line = staggered && o.auto_flowline;
    if (!(o.search.active() || flow || adaptive || auto_line)) return c;

    const Grid& grid = input.grid();
    grid.validate();
    const int frames = input.frame_count();
    if (frames < 2) throw Error("choose: the input has " + std::to_string(frames) + " frames, needs at least 2");
    if (auto_line) {
        // From the frames the plan will read (as many as the input has, if it is short: the plan says so).
        if (o.blocks < 1) throw Error("blocks: count is " + std::to_string(o.blocks) + ", must be at least 1");
        const int span = Schedule(fit_to_input(o, frames).schedule, o.blocks).span();
        const int first = std::clamp(o.schedule.start, 0, frames - 1);
        const AutoFlowLine picked = pick_flowline(input, first, std::min(span, frames - first), o.blocks);
        o.flowline = picked.line;
        o.auto_flowline = false;
        if (o.block_size == 0) o.block_size = picked.block_size;
        c.energy_covered = picked.energy_covered;
        c.frames_read = std::min(span, frames - first);
        if (!(o.search.active() || flow || adaptive)) return c;
    }
    const LoopSearch search = o.search;
    int loop_min = o.schedule.loop, loop_max = o.schedule.loop;
    if (search.loop_min != 0 || search.loop_max != 0) {
        if (search.loop_min < 2 || search.loop_max < search.loop_min)
            throw Error("loop search: K range [" + std::to_string(search.loop_min) + ", " + std::to_string(search.loop_max) +
                        "] is not 2 <= MIN <= MAX");
        loop_min = search.loop_min;
        loop_max = search.loop_max;
    }
    if (o.threads < 0) throw Error("choose: thread count is negative");
    if (staggered && o.blocks < 1) throw Error("blocks: count is " + std::to_string(o.blocks) + ", must be at least 1");

    // Evenly placed blocks (the whole grid as one block for simple and crossfade).
    std::vector<Block> blocks;
    if (staggered) {
        blocks = place_blocks(grid, o.flowline, o.blocks, o.block_size);
    } else {
        Block whole;
        whole.begin = {0, 0, 0};
        whole.end = grid.dims;
        whole.center = grid.origin + 0.5 * glm::dvec3(grid.dims) * grid.voxel_size;
        blocks.push_back(whole);
    }
    const Analysis an = analyse(input, blocks, flow ? &o.flowline : nullptr, o.blocks, control, o.threads);
    c.frames_read = frames;  // every frame, those of the automatic line again among them

    std::vector<double> line_times;
    if (flow) {
        line_times = travel_times(an, o.flowline.length(), frames, input.fps());
        o.schedule.block_times = block_times_at(line_times, o.blocks, {});
    }

    if (search.active()) {
        const int start_min = search.start ? 0 : o.schedule.start;
        const int start_max = search.start ? frames - 1 : o.schedule.start;
        double best = std::numeric_limits<double>::infinity();
        int best_start = -1, best_loop = -1;
        std::vector<double> costs;
        for (int start = start_min; start <= start_max; ++start)
            for (int loop = loop_min; loop <= loop_max; ++loop) {
                const std::vector<int> phases = phases_if_fit(o, start, loop, frames);
                if (phases.empty()) continue;
                const std::vector<double> m = block_mismatch(an, o, start, loop, phases);
                double cost = 0.0;
                for (double v : m) cost += v;
                costs.push_back(cost);
                if (cost < best) {
                    best = cost;
                    best_start = start;
                    best_loop = loop;
                }
            }
        if (best_start < 0)
            throw Error("loop search: no start in [" + std::to_string(start_min) + ", " + std::to_string(start_max) +
                        "] with K in [" + std::to_string(loop_min) + ", " + std::to_string(loop_max) + "] fits the input's " +
                        std::to_string(frames) + " frames");
        c.candidates = int(costs.size());
        std::nth_element(costs.begin(), costs.begin() + std::ptrdiff_t(costs.size() / 2), costs.end());
        const double median = costs[costs.size() / 2];
        c.mismatch_ratio = median > 0.0 ? best / median : 1.0;
        o.schedule.start = best_start;
        o.schedule.loop = best_loop;
        o.search = {};
    }

    if (adaptive) {
        const std::vector<int> phases = phases_if_fit(o, o.schedule.start, o.schedule.loop, frames);
        if (phases.empty())
            throw Error("placement adaptive: start " + std::to_string(o.schedule.start) + " and K = " +
                        std::to_string(o.schedule.loop) + " do not fit the input's " + std::to_string(frames) + " frames");
        std::vector<double> m = block_mismatch(an, o, o.schedule.start, o.schedule.loop, phases);
        for (std::size_t i = 0; i < m.size(); ++i)
            m[i] = blocks[i].empty() ? 0.0 : m[i] / double(blocks[i].voxel_count());  // per voxel
        o.block_positions = adaptive_positions(m);
        if (flow) o.schedule.block_times = block_times_at(line_times, o.blocks, o.block_positions);
    }
    if (flow) c.travel_frames = o.schedule.block_times.back();
    return c;
}

std::string Choice::summary() const {
    std::ostringstream s;
    const ScheduleOptions& so = options.schedule;
    if (energy_covered > 0.0) {
        const FlowLine& l = options.flowline;
        s << "flowline auto: " << l.points.size() << " points from (" << l.points.front().x << ", " << l.points.front().y
          << ", " << l.points.front().z << ") to (" << l.points.back().x << ", " << l.points.back().y << ", "
          << l.points.back().z << "), blocks of " << options.block_size << " voxels cover "
          << std::lround(100.0 * energy_covered) << "% of the kinetic energy\n";
    }
    if (options.phase == Phase::flow)
        s << "phase flow: the flow takes " << travel_frames << " frames from the first block to the last\n";
    if (options.placement == Placement::adaptive) {
        const std::vector<double>& p = options.block_positions;
        double closest = 1.0, widest = 0.0;
        for (std::size_t i = 1; i < p.size(); ++i) {
            closest = std::min(closest, p[i] - p[i - 1]);
            widest = std::max(widest, p[i] - p[i - 1]);
        }
        if (p.size() > 1)
            s << "placement adaptive: block spacing from " << closest * 100.0 << "% to " << widest * 100.0
              << "% of the line, densest where the loop's frames differ most\n";
    }
    if (candidates > 0)
        s << "loop search: start " << so.start << ", K = " << so.loop << ", the best of " << candidates
          << " (start, K) that fit: mismatch " << mismatch_ratio << " of their median\n";
    return s.str();
}

BakePlan plan_bake(FrameSource& input, const BakeOptions& options, const BakeControl& control, Choice* chosen) {
    Choice c = choose(input, options, control);
    BakePlan plan(input.grid(), c.options, input.frame_count());
    if (chosen) *chosen = std::move(c);
    return plan;
}

}  // namespace loopfield
