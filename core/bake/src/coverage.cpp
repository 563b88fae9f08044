#include "loopfield/coverage.hpp"

#include <algorithm>
#include <cstdio>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"

namespace loopfield {
namespace {

std::string percent(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g %%", 100.0 * share);
    return buf;
}

// The frames [first, first + count) thinned to at most `most` (0: all), evenly, both ends kept.
std::vector<int> sampled_frames(int first, int count, int most) {
    const int m = most > 0 ? std::min(most, count) : count;
    std::vector<int> frames;
    for (int i = 0; i < m; ++i)
        frames.push_back(first + (m == 1 ? 0 : int(std::lround(double(i) * (count - 1) / double(m - 1)))));
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return frames;
}

// The centre of the block lies beyond the outermost voxel centres on some axis.
bool at_edge(const Grid& grid, const Block& block) {
    const glm::dvec3 u = grid.continuous_index(block.center);
    constexpr double slack = 1e-6;  // a centre placed exactly on a boundary voxel's centre is inside
    for (int a = 0; a < 3; ++a)
        if (!(u[a] >= -slack && u[a] <= double(grid.dims[a] - 1) + slack)) return true;
    return false;
}

}  // namespace

BakeCoverage measure_coverage(FrameSource& input, const BakePlan& plan, const CoverageOptions& options,
                              const BakeControl& control) {
    const Grid& grid = plan.grid();
    if (input.grid() != grid)
        throw Error("coverage: input grid (" + describe(input.grid()) + ") differs from the plan's (" + describe(grid) +
                    ")");
    if (input.frame_count() < plan.required_frames())
        throw Error("coverage: the plan needs " + std::to_string(plan.required_frames()) + " input frames (start " +
                    std::to_string(plan.schedule().options().start) + " + span " +
                    std::to_string(plan.schedule().span()) + "), the input has " + std::to_string(input.frame_count()));
    if (options.max_frames < 0) throw Error("coverage: max_frames is " + std::to_string(options.max_frames) + ", must be >= 0");

    BakeCoverage c;
    c.first_frame = plan.schedule().options().start;
    c.frame_count = plan.schedule().span();
    c.voxels = grid.voxel_count();
    c.uncovered_voxels = plan.uncovered_voxels();
    c.covered_voxels = c.voxels - c.uncovered_voxels;
    const std::vector<Block>& blocks = plan.blocks();
    c.blocks = int(blocks.size());
    if (plan.schedule().options().kind != ScheduleKind::staggered || blocks.empty()) return c;  // every voxel alike

    for (const Block& b : blocks) {
        if (b.empty()) ++c.empty_blocks;
        if (b.empty() || at_edge(grid, b)) ++c.edge_blocks;
    }
    std::vector<bool> covered(c.voxels, false);
    for (const Block& b : blocks)
        for (int z = b.begin.z; z < b.end.z; ++z)
            for (int y = b.begin.y; y < b.end.y; ++y)
                for (int x = b.begin.x; x < b.end.x; ++x) covered[grid.index(x, y, z)] = true;

    const std::vector<int> frames = sampled_frames(c.first_frame, c.frame_count, options.max_frames);
    double inside = 0.0, total = 0.0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (control.cancel && control.cancel->load()) throw Cancelled();
        const std::shared_ptr<const Frame> f = input.load(frames[i]);
        validate_frame(grid, *f, "input frame " + std::to_string(frames[i]));
        for (std::size_t v = 0; v < c.voxels; ++v) {
            const double e = double(glm::dot((*f)[v], (*f)[v]));
            total += e;
            if (covered[v]) inside += e;
        }
        if (control.progress) control.progress(int(i + 1), int(frames.size()));
    }
    c.frames_sampled = int(frames.size());
    c.energy_covered = total > 0.0 ? inside / total : 0.0;

    const std::string sample = c.frames_sampled == c.frame_count
                                   ? "the " + std::to_string(c.frame_count) + " input frames the plan reads"
                                   : std::to_string(c.frames_sampled) + " of the " + std::to_string(c.frame_count) +
                                         " input frames the plan reads";
    if (!(total > 0.0)) {
        c.warnings.push_back(sample + " hold no motion: the loop will be still");
    } else if (c.energy_covered < options.min_energy_share) {
        c.warnings.push_back("the blocks cover " + percent(c.energy_covered) +
                             " of the flow's kinetic energy (time-mean |v|^2 over " + sample + "), less than " +
                             percent(options.min_energy_share) + "; " + std::to_string(c.uncovered_voxels) + " of " +
                             std::to_string(c.voxels) +
                             " voxels are in no block. Check the flow line's coordinates and the voxel size, or "
                             "try the automatic flow line or larger blocks");
    }
    if (c.blocks > 0 && double(c.edge_blocks) > options.max_edge_share * double(c.blocks)) {
        std::string w = std::to_string(c.edge_blocks) + " of " + std::to_string(c.blocks) +
                        " blocks have their centre outside the grid's voxel centres (within half a voxel of its "
                        "boundary or beyond), so they pile up at its edge";
        if (c.empty_blocks) w += " (" + std::to_string(c.empty_blocks) + " lie wholly outside it)";
        w += "; check the flow line's coordinates against the grid (" + describe(grid) + ")";
        c.warnings.push_back(w);
    }
    return c;
}

std::string describe(const BakeCoverage& c) {
    std::string s = std::to_string(c.blocks) + " blocks cover " + percent(c.energy_covered) +
                    " of the flow's kinetic energy; " + std::to_string(c.covered_voxels) + " of " +
                    std::to_string(c.voxels) + " voxels in a block, " + std::to_string(c.uncovered_voxels) +
                    " in none; " + std::to_string(c.edge_blocks) + " blocks at the grid's edge";
    if (c.empty_blocks) s += " (" + std::to_string(c.empty_blocks) + " wholly outside it)";
    return s;
}

BakeMemory estimate_bake_memory(const BakePlan& plan, int frames_per_group, int scalar_channels) {
    if (frames_per_group < 0)
        throw Error("memory: frames_per_group is " + std::to_string(frames_per_group) + ", must be >= 0");
    if (scalar_channels < 0)
        throw Error("memory: scalar_channels is " + std::to_string(scalar_channels) + ", must be >= 0");
    const Grid& grid = plan.grid();
    const std::size_t voxels = grid.voxel_count();
    const Schedule& schedule = plan.schedule();
    const int K = plan.frame_count();
    BakeMemory m;
    m.frame_bytes = voxels * 3 * sizeof(float);
    m.output_bytes = m.frame_bytes;

    const bool keep_variance = plan.options().keep_variance && schedule.options().seam_blend > 0;
    if (keep_variance) m.input_loads += schedule.span();
    // bake() holds the frames each output frame reads, keeping those the next one reads too.
    std::vector<int> previous;
    for (int t = 0; t < K; ++t) {
        std::vector<int> held = plan.recipes(t).frames_read;
        for (int f : held) m.input_loads += std::binary_search(previous.begin(), previous.end(), f) ? 0 : 1;
        m.peak_input_frames = std::max(m.peak_input_frames, int(held.size()));
        previous = std::move(held);
    }
    m.input_bytes = std::size_t(m.peak_input_frames) * m.frame_bytes;
    // The mean is made as double sums (24 bytes a voxel) with one frame loaded, then kept as float.
    if (keep_variance) m.mean_bytes = std::max(voxels * 3 * sizeof(float), voxels * 3 * sizeof(double));
    m.plan_bytes = voxels * sizeof(std::uint32_t) + plan.voxel_phases().size() * sizeof(float);
    if (plan.options().project) m.projection_bytes = voxels * 15 * sizeof(double);
    if (frames_per_group > 0) m.encoder_bytes = std::size_t(std::min(frames_per_group, K)) * m.frame_bytes;
    // A channel is a third of the velocity's frames and mean; its double sum, made after the velocity's
    // mean, fits in what that one's sum took.
    m.channel_bytes = std::size_t(scalar_channels) * (m.input_bytes + m.output_bytes + (keep_variance ? m.frame_bytes : 0)) / 3;
    m.total_bytes = m.input_bytes + m.output_bytes + m.mean_bytes + m.plan_bytes + m.projection_bytes + m.encoder_bytes +
                    m.channel_bytes;
    return m;
}

}  // namespace loopfield
