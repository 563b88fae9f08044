#include "loopfield/bake.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"
#include "parallel.hpp"

namespace loopfield {

const char* to_string(Fill fill) {
    switch (fill) {
        case Fill::zero: return "zero";
        case Fill::simple: return "simple";
        case Fill::nearest: return "nearest";
    }
    return "?";
}

Fill parse_fill(const std::string& name) {
    for (Fill f : {Fill::zero, Fill::simple, Fill::nearest})
        if (name == to_string(f)) return f;
    throw Error("fill: '" + name + "' is not one of zero, simple, nearest");
}

namespace {

bool is_staggered(const BakeOptions& o) { return o.schedule.kind == ScheduleKind::staggered; }

int validated_block_count(const BakeOptions& o) {
    if (!is_staggered(o)) return 0;
    if (o.blocks < 1) throw Error("blocks: count is " + std::to_string(o.blocks) + ", must be at least 1");
    return o.blocks;
}

}  // namespace

BakePlan::BakePlan(const Grid& grid, const BakeOptions& options)
    : grid_(grid), options_(options), schedule_(options.schedule, validated_block_count(options)) {
    grid_.validate();
    if (options_.threads < 0) throw Error("bake: thread count is negative");
    const std::size_t voxels = grid_.voxel_count();

    if (!is_staggered(options_)) {
        // One group, the global recipe, for every voxel.
        voxel_group_.assign(voxels, 0);
        group_blocks_.push_back({});
        group_zero_.push_back(false);
        group_sizes_.push_back(voxels);
        return;
    }

    blocks_ = place_blocks(grid_, options_.flowline, options_.blocks, options_.block_size);

    // Cover groups as a trie over block indices: group 0 is the empty set, and adding block i
    // to a voxel of group g moves it to child(g, i). Blocks are added in index order, so each
    // set of blocks has exactly one node, and memory stays at one group id per voxel.
    group_blocks_.push_back({});
    group_zero_.push_back(false);
    voxel_group_.assign(voxels, 0);
    std::map<std::pair<std::uint32_t, int>, std::uint32_t> children;
    auto child = [&](std::uint32_t parent, int block) {
        auto [it, inserted] = children.emplace(std::make_pair(parent, block), std::uint32_t(group_blocks_.size()));
        if (inserted) {
            std::vector<int> set = group_blocks_[parent];
            set.push_back(block);
            group_blocks_.push_back(std::move(set));
            group_zero_.push_back(false);
        }
        return it->second;
    };
    for (int i = 0; i < int(blocks_.size()); ++i) {
        const Block& b = blocks_[std::size_t(i)];
        // Neighbouring voxels mostly share a group: remember the last transition.
        std::uint32_t last_from = UINT32_MAX, last_to = 0;
        for (int z = b.begin.z; z < b.end.z; ++z)
            for (int y = b.begin.y; y < b.end.y; ++y)
                for (int x = b.begin.x; x < b.end.x; ++x) {
                    std::uint32_t& g = voxel_group_[grid_.index(x, y, z)];
                    if (g != last_from) {
                        last_from = g;
                        last_to = child(g, i);
                    }
                    g = last_to;
                }
    }

    // Voxels left in group 0 are covered by no block: the fill decides what they read.
    std::uint32_t zero_group = UINT32_MAX;
    for (int z = 0; z < grid_.dims.z; ++z)
        for (int y = 0; y < grid_.dims.y; ++y)
            for (int x = 0; x < grid_.dims.x; ++x) {
                std::uint32_t& g = voxel_group_[grid_.index(x, y, z)];
                if (g != 0) continue;
                ++uncovered_;
                switch (options_.fill) {
                    case Fill::simple: break;  // group 0: the empty set follows the global (simple) recipe
                    case Fill::zero:
                        if (zero_group == UINT32_MAX) {
                            zero_group = std::uint32_t(group_blocks_.size());
                            group_blocks_.push_back({});
                            group_zero_.push_back(true);
                        }
                        g = zero_group;
                        break;
                    case Fill::nearest: {
                        const glm::dvec3 c = grid_.voxel_center(x, y, z);
                        int best = 0;
                        double best_d = std::numeric_limits<double>::infinity();
                        for (int i = 0; i < int(blocks_.size()); ++i) {
                            const glm::dvec3 d = blocks_[std::size_t(i)].center - c;
                            const double d2 = glm::dot(d, d);
                            if (d2 < best_d) {  // strict: ties go to the lower index
                                best_d = d2;
                                best = i;
                            }
                        }
                        g = child(0, best);  // the node of the set {best}
                        break;
                    }
                }
            }
    group_sizes_.assign(group_blocks_.size(), 0);
    for (std::uint32_t g : voxel_group_) ++group_sizes_[g];
}

std::vector<FrameWeight> BakePlan::recipe(std::size_t group, long long t) const {
    if (group >= group_blocks_.size()) throw Error("bake plan: group " + std::to_string(group) + " out of range");
    if (group_zero_[group]) return {};
    const std::vector<int>& set = group_blocks_[group];
    if (set.empty()) return schedule_.global_recipe(t);
    std::map<int, int> count_per_frame;  // ordered: terms come out ascending by frame
    for (int block : set) ++count_per_frame[schedule_.block_frame(block, t)];
    std::vector<FrameWeight> terms;
    terms.reserve(count_per_frame.size());
    for (const auto& [frame, count] : count_per_frame)
        terms.push_back({frame, count == int(set.size()) ? 1.0f : float(double(count) / double(set.size()))});
    return terms;
}

std::string BakePlan::summary() const {
    std::ostringstream s;
    const ScheduleOptions& so = schedule_.options();
    s << to_string(so.kind) << ", K = " << so.loop << ", start " << so.start;
    if (so.kind == ScheduleKind::crossfade) s << ", blend " << so.blend;
    if (so.kind == ScheduleKind::staggered) {
        s << ", step " << so.step << ", " << blocks_.size() << " blocks of " << options_.block_size << " voxels, fill "
          << to_string(options_.fill) << "; " << uncovered_ << " of " << grid_.voxel_count()
          << " voxels covered by no block";
        const auto empty = std::count_if(blocks_.begin(), blocks_.end(), [](const Block& b) { return b.empty(); });
        if (empty) s << ", " << empty << " blocks outside the grid";
    }
    s << "; needs " << required_frames() << " input frames";
    return s.str();
}

void bake(FrameSource& input, const BakePlan& plan, const FrameSink& sink, const BakeControl& control) {
    if (input.grid() != plan.grid())
        throw Error("bake: input grid (" + describe(input.grid()) + ") differs from the plan's (" + describe(plan.grid()) + ")");
    if (input.frame_count() < plan.required_frames())
        throw Error("bake: the plan needs " + std::to_string(plan.required_frames()) + " input frames (start " +
                    std::to_string(plan.schedule().options().start) + " + span " + std::to_string(plan.schedule().span()) +
                    "), the input has " + std::to_string(input.frame_count()));
    if (!sink) throw Error("bake: no frame sink given");

    const int K = plan.loop();
    const std::size_t voxels = plan.grid().voxel_count();
    const std::vector<std::uint32_t>& voxel_group = plan.voxel_groups();

    // Per group, the recipe terms as (slot in `frames`, weight).
    struct Term {
        std::uint32_t slot;
        float weight;
    };
    std::vector<std::vector<Term>> terms(plan.group_count());
    std::map<int, std::shared_ptr<const Frame>> loaded;  // input frames the current output frame reads
    Frame out(voxels);

    // A cover group's voxels lie in runs along x: the unit of work, copied whole where the blocks agree.
    struct Run {
        std::size_t begin, end;
        std::uint32_t group;
    };
    std::vector<Run> runs;
    for (std::size_t v = 0; v < voxels; ++v) {
        if (runs.empty() || runs.back().group != voxel_group[v]) runs.push_back({v, v, voxel_group[v]});
        runs.back().end = v + 1;
    }

    for (int t = 0; t < K; ++t) {
        if (control.cancel && control.cancel->load()) throw Cancelled();
        std::vector<std::vector<FrameWeight>> recipes(plan.group_count());
        std::map<int, std::uint32_t> slot_of_frame;
        for (std::size_t g = 0; g < recipes.size(); ++g) {
            if (plan.group_size(g) == 0) continue;  // no voxel reads it: load nothing for it
            recipes[g] = plan.recipe(g, t);
            for (const FrameWeight& fw : recipes[g]) slot_of_frame.emplace(fw.frame, 0);
        }
        // Keep the frames still needed, drop the others, load the new ones.
        for (auto it = loaded.begin(); it != loaded.end();)
            it = slot_of_frame.count(it->first) ? std::next(it) : loaded.erase(it);
        std::vector<const glm::vec3*> frames;
        for (auto& [frame, slot] : slot_of_frame) {
            auto it = loaded.find(frame);
            if (it == loaded.end()) {
                std::shared_ptr<const Frame> f = input.load(frame);
                validate_frame(plan.grid(), *f, "input frame " + std::to_string(frame));
                it = loaded.emplace(frame, std::move(f)).first;
            }
            slot = std::uint32_t(frames.size());
            frames.push_back(it->second->data());
        }
        for (std::size_t g = 0; g < recipes.size(); ++g) {
            terms[g].clear();
            for (const FrameWeight& fw : recipes[g]) terms[g].push_back({slot_of_frame[fw.frame], fw.weight});
        }

        detail::parallel_for(runs.size(), plan.options().threads, [&](std::size_t first, std::size_t last) {
            for (std::size_t r = first; r < last; ++r) {
                const Run& run = runs[r];
                const std::vector<Term>& ts = terms[run.group];
                if (ts.size() == 1 && ts[0].weight == 1.0f) {  // the blocks agree: an exact copy
                    std::memcpy(&out[run.begin], frames[ts[0].slot] + run.begin, (run.end - run.begin) * sizeof(glm::vec3));
                    continue;
                }
                for (std::size_t v = run.begin; v < run.end; ++v) {
                    glm::vec3 acc(0.0f);
                    for (const Term& term : ts) acc += term.weight * frames[term.slot][v];
                    out[v] = acc;
                }
            }
        });
        sink(t, out);
        if (control.progress) control.progress(t + 1, K);
    }
    // A stop asked for during the last frame's progress call is honoured too.
    if (control.cancel && control.cancel->load()) throw Cancelled();
}

Sequence bake_sequence(FrameSource& input, const BakePlan& plan, const BakeControl& control) {
    Sequence out;
    out.grid = input.grid();
    out.fps = input.fps();
    out.frames.reserve(std::size_t(plan.loop()));
    bake(input, plan, [&](int, const Frame& frame) { out.frames.push_back(frame); }, control);
    return out;
}

Sequence bake_sequence(const Sequence& input, const BakeOptions& options, const BakeControl& control) {
    input.grid.validate();
    SequenceSource source(input);
    return bake_sequence(source, BakePlan(input.grid, options), control);
}

}  // namespace loopfield
