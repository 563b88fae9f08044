#include "loopfield/bake.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>

#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "finite.hpp"
#include "parallel.hpp"

namespace loopfield {

const char* to_string(Overlap overlap) {
    switch (overlap) {
        case Overlap::average: return "average";
        case Overlap::smooth: return "smooth";
    }
    return "?";
}

Overlap parse_overlap(const std::string& name) {
    for (Overlap o : {Overlap::average, Overlap::smooth})
        if (name == to_string(o)) return o;
    throw Error("overlap: '" + name + "' is not one of average, smooth");
}

const char* to_string(Fill fill) {
    switch (fill) {
        case Fill::zero: return "zero";
        case Fill::simple: return "simple";
        case Fill::nearest: return "nearest";
        case Fill::blend: return "blend";
    }
    return "?";
}

Fill parse_fill(const std::string& name) {
    for (Fill f : {Fill::zero, Fill::simple, Fill::nearest, Fill::blend})
        if (name == to_string(f)) return f;
    throw Error("fill: '" + name + "' is not one of zero, simple, nearest, blend");
}

const char* to_string(Phase phase) {
    switch (phase) {
        case Phase::linear: return "linear";
        case Phase::flow: return "flow";
    }
    return "?";
}

Phase parse_phase(const std::string& name) {
    for (Phase p : {Phase::linear, Phase::flow})
        if (name == to_string(p)) return p;
    throw Error("phase: '" + name + "' is not one of linear, flow");
}

const char* to_string(Placement placement) {
    switch (placement) {
        case Placement::uniform: return "uniform";
        case Placement::adaptive: return "adaptive";
    }
    return "?";
}

Placement parse_placement(const std::string& name) {
    for (Placement p : {Placement::uniform, Placement::adaptive})
        if (name == to_string(p)) return p;
    throw Error("placement: '" + name + "' is not one of uniform, adaptive");
}

BakeOptions BakeOptions::paper() {
    BakeOptions o;
    o.overlap = Overlap::average;
    o.fill = Fill::nearest;
    o.schedule.seam_blend = 0;
    o.schedule.step = 1.0;
    o.keep_variance = false;
    o.project = false;
    return o;
}

namespace {

bool is_staggered(const BakeOptions& o) { return o.schedule.kind == ScheduleKind::staggered; }

int validated_block_count(const BakeOptions& o) {
    // The choices made from the input's frames must be made before planning.
    const char* needs_input = "; it is made from the input's frames (plan the bake with plan_bake())";
    if (o.search.active()) throw Error(std::string("bake plan: the loop search is not done") + needs_input);
    if (!is_staggered(o)) {
        if (o.phase != Phase::linear || o.placement != Placement::uniform || !o.block_positions.empty() ||
            !o.schedule.block_times.empty() || o.auto_flowline)
            throw Error(std::string("bake plan: phase, placement, block positions and the automatic flow line apply ") +
                        "to the staggered schedule, not " + to_string(o.schedule.kind));
        return 0;
    }
    if (o.auto_flowline) throw Error(std::string("bake plan: the automatic flow line is not picked") + needs_input);
    if (o.phase == Phase::flow && o.schedule.block_times.empty())
        throw Error(std::string("bake plan: the flow phase's block times are not chosen") + needs_input);
    if (o.placement == Placement::adaptive && o.block_positions.empty())
        throw Error(std::string("bake plan: the adaptive block positions are not chosen") + needs_input);
    if (o.blocks < 1) throw Error("blocks: count is " + std::to_string(o.blocks) + ", must be at least 1");
    return o.blocks;
}

// The smooth phase at a point: the blocks' phases weighted by exp(-d^2 / (2 sigma^2)), d the
// distance to each block's centre and sigma half a block side. A partition of unity that is
// smooth everywhere, close to the nearest blocks' phases inside the blocks and a
// distance-weighted blend of the nearest ones outside. Summed relative to the nearest block,
// so far from every block the weights do not underflow.
class SmoothPhase {
public:
    SmoothPhase(const std::vector<Block>& blocks, const Schedule& schedule, double sigma)
        : inv_two_sigma2_(1.0 / (2.0 * sigma * sigma)) {
        for (std::size_t i = 0; i < blocks.size(); ++i) {
            centres_.push_back(blocks[i].center);
            phases_.push_back(double(schedule.phase(int(i))));
        }
        d2_.resize(centres_.size());
    }

    double operator()(const glm::dvec3& p) {
        double nearest = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < centres_.size(); ++i) {
            const glm::dvec3 d = centres_[i] - p;
            d2_[i] = glm::dot(d, d);
            nearest = std::min(nearest, d2_[i]);
        }
        double sum = 0.0, weighted = 0.0;
        for (std::size_t i = 0; i < centres_.size(); ++i) {
            const double w = std::exp((nearest - d2_[i]) * inv_two_sigma2_);
            sum += w;
            weighted += w * phases_[i];
        }
        return weighted / sum;
    }

private:
    double inv_two_sigma2_;
    std::vector<glm::dvec3> centres_;
    std::vector<double> phases_;
    std::vector<double> d2_;  // scratch
};

}  // namespace

BakeOptions fit_to_input(BakeOptions o, int input_frames) {
    ScheduleOptions& s = o.schedule;
    if (s.step != ScheduleOptions::fit_step) return o;
    if (o.schedule.kind != ScheduleKind::staggered) {  // the step is the staircase's alone
        s.step = 1.0;
        return o;
    }
    if (input_frames <= 0) throw Error("bake plan: the step that fits the input needs the input's frame count");
    const int needed = minimum_input_frames(o), spare = input_frames - needed;
    if (spare < 0)
        throw Error("bake plan: the input has " + std::to_string(input_frames) + " frames; from start " +
                    std::to_string(s.start) + " a loop of K = " + std::to_string(s.loop) + " with a seam blend of " +
                    std::to_string(s.seam_blend_frames()) + " needs at least " + std::to_string(needed));
    const double last_time = s.block_times.empty() ? double(o.blocks - 1) : s.block_times.back();
    s.step = last_time > 0.0 ? std::min(1.0, double(spare) / last_time) : 1.0;
    return o;
}

int minimum_input_frames(const BakeOptions& o) {
    const ScheduleOptions& s = o.schedule;
    if (is_staggered(o) && s.step == ScheduleOptions::fit_step) return s.start + s.loop + s.seam_blend_frames();
    return Schedule(fit_to_input(o, 0).schedule, validated_block_count(o)).required_frames();
}

BakePlan::BakePlan(const Grid& grid, const BakeOptions& options, int input_frames)
    : grid_(grid),
      options_(fit_to_input(options, input_frames)),
      schedule_(options_.schedule, validated_block_count(options_)) {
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

    blocks_ = place_blocks(grid_, options_.flowline, options_.blocks, options_.block_size, options_.block_positions);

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

    // Voxels that loop at their own, smooth phase: the covered ones with the smooth overlap,
    // the uncovered ones with the blend fill.
    const bool smooth_covered = options_.overlap == Overlap::smooth;
    if (smooth_covered || options_.fill == Fill::blend) {
        phase_group_ = std::uint32_t(group_blocks_.size());
        group_blocks_.push_back({});
        group_zero_.push_back(false);
    }

    // Voxels left in group 0 are covered by no block: the fill decides what they read.
    std::uint32_t zero_group = UINT32_MAX;
    for (int z = 0; z < grid_.dims.z; ++z)
        for (int y = 0; y < grid_.dims.y; ++y)
            for (int x = 0; x < grid_.dims.x; ++x) {
                std::uint32_t& g = voxel_group_[grid_.index(x, y, z)];
                if (g != 0) {
                    if (smooth_covered) g = phase_group_;
                    continue;
                }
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
                    case Fill::blend: g = phase_group_; break;
                }
            }

    if (phase_group_ != UINT32_MAX) {
        voxel_phase_.assign(voxels, 0.0f);
        const double sigma = 0.5 * double(options_.block_size) * grid_.voxel_size;
        detail::parallel_for(std::size_t(grid_.dims.z), options_.threads, [&](std::size_t z0, std::size_t z1) {
            SmoothPhase phase(blocks_, schedule_, sigma);
            for (int z = int(z0); z < int(z1); ++z)
                for (int y = 0; y < grid_.dims.y; ++y)
                    for (int x = 0; x < grid_.dims.x; ++x) {
                        const std::size_t v = grid_.index(x, y, z);
                        if (voxel_group_[v] == phase_group_) voxel_phase_[v] = float(phase(grid_.voxel_center(x, y, z)));
                    }
        });
    }
    group_sizes_.assign(group_blocks_.size(), 0);
    for (std::uint32_t g : voxel_group_) ++group_sizes_[g];
    if (phase_group_ != UINT32_MAX && group_sizes_[phase_group_] > 0) {
        phase_min_ = std::numeric_limits<float>::infinity();
        phase_max_ = -std::numeric_limits<float>::infinity();
        for (std::size_t v = 0; v < voxels; ++v)
            if (voxel_group_[v] == phase_group_) {
                phase_min_ = std::min(phase_min_, voxel_phase_[v]);
                phase_max_ = std::max(phase_max_, voxel_phase_[v]);
            }
    }
}

BakePlan::FrameRecipes BakePlan::recipes(int t) const {
    FrameRecipes r;
    r.groups.resize(group_blocks_.size());
    std::set<int> frames;
    for (std::size_t g = 0; g < group_blocks_.size(); ++g) {
        if (group_sizes_[g] == 0 || g == phase_group_) continue;  // no voxel reads it
        r.groups[g] = recipe(g, t);
        for (const FrameWeight& fw : r.groups[g]) frames.insert(fw.frame);
    }
    // A phase voxel (phase p) reads start + t + jK, j = -floor((t - p) / K) >= 0, and within its
    // seam blend also j + 1; the phases' range bounds the j any voxel needs, and one more on each
    // side covers rounding (a frame more than needed is harmless).
    if (phase_group_ != UINT32_MAX && group_sizes_[phase_group_] > 0) {
        const int K = frame_count(), first = schedule_.options().start + t;
        const int j_lo = std::max(0, int(std::floor((double(phase_min_) - t) / K)));
        const int j_last = std::max(0, int(std::ceil((double(phase_max_) - t) / K))) + 2;
        for (int j = j_lo; j <= j_last; ++j)
            if (first + j * K < required_frames()) frames.insert(first + j * K);
    }
    r.frames_read.assign(frames.begin(), frames.end());
    return r;
}

std::vector<FrameWeight> BakePlan::recipe(std::size_t group, long long t) const {
    if (group >= group_blocks_.size()) throw Error("bake plan: group " + std::to_string(group) + " out of range");
    if (group == phase_group_) throw Error("bake plan: the phase group's voxels each have their own recipe");
    if (group_zero_[group]) return {};
    const std::vector<int>& set = group_blocks_[group];
    if (set.empty()) return schedule_.global_recipe(t);
    // Each block's share (1 / blocks, split by its seam blend) summed per frame. Without a seam
    // blend the sums are whole counts, so the weights are exactly count / blocks.
    std::map<int, double> share_per_frame;  // ordered: terms come out ascending by frame
    for (int block : set) {
        FrameWeight parts[2];
        const int count = schedule_.phase_recipe(double(schedule_.phase(block)), t, parts);
        for (int p = 0; p < count; ++p) share_per_frame[parts[p].frame] += double(parts[p].weight);
    }
    std::vector<FrameWeight> terms;
    terms.reserve(share_per_frame.size());
    for (const auto& [frame, share] : share_per_frame)
        terms.push_back({frame, share == double(set.size()) ? 1.0f : float(share / double(set.size()))});
    return terms;
}

std::string BakePlan::summary() const {
    std::ostringstream s;
    const ScheduleOptions& so = schedule_.options();
    s << to_string(so.kind) << ", K = " << so.loop << ", start " << so.start;
    if (so.kind == ScheduleKind::crossfade) s << ", blend " << so.blend;
    if (so.kind == ScheduleKind::staggered) {
        s << ", step " << so.step << ", phase " << to_string(options_.phase) << " (last block at "
          << schedule_.phase(schedule_.block_count() - 1) << " frames), " << blocks_.size() << " blocks of "
          << options_.block_size << " voxels placed " << to_string(options_.placement) << ", overlap "
          << to_string(options_.overlap) << ", fill " << to_string(options_.fill) << ", seam blend " << so.seam_blend;
        if (options_.keep_variance) s << " keeping variance";
        s << "; " << uncovered_ << " of " << grid_.voxel_count() << " voxels covered by no block";
        const auto empty = std::count_if(blocks_.begin(), blocks_.end(), [](const Block& b) { return b.empty(); });
        if (empty) s << ", " << empty << " blocks outside the grid";
    }
    s << "; needs " << required_frames() << " input frames";
    return s.str();
}

namespace {

// Per voxel, the mean over the input frames the plan reads: the centre about which
// keep_variance scales blended fluctuations.
std::vector<glm::vec3> temporal_mean(FrameSource& input, const BakePlan& plan, const BakeControl& control,
                                     const std::function<void(int, const Frame&)>& validate, detail::ThreadPool& pool) {
    const std::size_t voxels = plan.grid().voxel_count();
    const int first = plan.schedule().options().start, count = plan.schedule().span();
    std::vector<glm::dvec3> sum(voxels, glm::dvec3(0.0));
    for (int f = first; f < first + count; ++f) {
        if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
        const std::shared_ptr<const Frame> frame = input.load(f);
        validate(f, *frame);
        pool.for_chunks(voxels, [&](std::size_t v0, std::size_t v1) {
            for (std::size_t v = v0; v < v1; ++v) sum[v] += glm::dvec3((*frame)[v]);
        });
    }
    std::vector<glm::vec3> mean(voxels);
    for (std::size_t v = 0; v < voxels; ++v) mean[v] = glm::vec3(sum[v] / double(count));
    return mean;
}

// One output voxel from its recipe's input values: the weighted sum, or with keep_variance the
// mean plus the weighted sum of fluctuations over sqrt(sum of squared weights).
struct Blender {
    const glm::vec3* mean;  // null: plain weighted sum

    template <class Term, class Value>
    glm::vec3 operator()(const Term* terms, int count, std::size_t v, const Value& value) const {
        glm::vec3 acc(0.0f);
        if (!mean) {
            for (int i = 0; i < count; ++i) acc += terms[i].weight * value(terms[i], v);
            return acc;
        }
        if (count == 0) return acc;
        float w2 = 0.0f;
        for (int i = 0; i < count; ++i) {
            acc += terms[i].weight * (value(terms[i], v) - mean[v]);
            w2 += terms[i].weight * terms[i].weight;
        }
        return mean[v] + acc / std::sqrt(w2);
    }
};

// Blender's plain weighted sum over voxels [begin, end) of one cover group, term by term over the
// run's floats: the same operations in the same order per value (0 + w0 a + w1 b ...), in loops the
// compiler vectorizes.
template <class Term>
void weighted_sum(const Term* terms, std::size_t count, const glm::vec3* const* frames, std::size_t begin,
                  std::size_t end, float* out) {
    const std::size_t n = 3 * (end - begin);
    const float* first = &frames[terms[0].slot][begin].x;
    const float w0 = terms[0].weight;
    for (std::size_t i = 0; i < n; ++i) out[i] = 0.0f + w0 * first[i];
    for (std::size_t k = 1; k < count; ++k) {
        const float* in = &frames[terms[k].slot][begin].x;
        const float w = terms[k].weight;
        for (std::size_t i = 0; i < n; ++i) out[i] += w * in[i];
    }
}

}  // namespace

void bake(FrameSource& input, const BakePlan& plan, const FrameSink& sink, const BakeControl& control) {
    if (input.grid() != plan.grid())
        throw Error("bake: input grid (" + describe(input.grid()) + ") differs from the plan's (" + describe(plan.grid()) + ")");
    if (input.frame_count() < plan.required_frames())
        throw Error("bake: the plan needs " + std::to_string(plan.required_frames()) + " input frames (start " +
                    std::to_string(plan.schedule().options().start) + " + span " + std::to_string(plan.schedule().span()) +
                    "), the input has " + std::to_string(input.frame_count()));
    if (!sink) throw Error("bake: no frame sink given");

    const int K = plan.frame_count();
    const Schedule& schedule = plan.schedule();
    const std::size_t voxels = plan.grid().voxel_count();
    const std::vector<std::uint32_t>& voxel_group = plan.voxel_groups();
    const std::vector<float>& voxel_phase = plan.voxel_phases();
    const std::uint32_t phase_group = plan.phase_group();
    detail::ThreadPool pool(plan.options().threads);  // one set of threads for every output frame
    // Each input frame is validated the first time it is read (a frame is read again when an output
    // frame needs it after others did not), on the pool's threads.
    std::vector<bool> validated(std::size_t(plan.required_frames()), false);
    const auto validate = [&](int index, const Frame& frame) {
        if (validated[std::size_t(index)]) return;
        detail::validate_frame(pool, plan.grid(), frame, "input frame " + std::to_string(index));
        validated[std::size_t(index)] = true;
    };
    const bool keep_variance = plan.options().keep_variance && schedule.options().seam_blend > 0;
    const std::vector<glm::vec3> mean =
        keep_variance ? temporal_mean(input, plan, control, validate, pool) : std::vector<glm::vec3>();
    const Blender blend{mean.empty() ? nullptr : mean.data()};

    // Per group, the recipe terms as (slot in `frames`, weight).
    struct Term {
        std::uint32_t slot;
        float weight;
    };
    std::vector<std::vector<Term>> terms(plan.group_count());
    std::map<int, std::shared_ptr<const Frame>> loaded;  // input frames the current output frame reads
    Frame out(voxels);

    // A cover group's voxels lie in runs along x, copied whole where the blocks agree. Runs are cut
    // at max_run voxels, so that threads share a grid that is one group (every voxel on its own
    // smooth phase) as evenly as one of many small groups; a thread takes runs_per_task at a time.
    struct Run {
        std::size_t begin, end;
        std::uint32_t group;
    };
    constexpr std::size_t max_run = 4096, runs_per_task = 16;
    std::vector<Run> runs;
    for (std::size_t v = 0; v < voxels; ++v) {
        if (runs.empty() || runs.back().group != voxel_group[v] || runs.back().end - runs.back().begin == max_run)
            runs.push_back({v, v, voxel_group[v]});
        runs.back().end = v + 1;
    }
    auto phase_recipe = [&](std::size_t v, int t, FrameWeight parts[2]) {
        return schedule.phase_recipe(double(voxel_phase[v]), t, parts);
    };

    std::optional<DivergenceProjector> projector;
    if (plan.options().project) {
        ProjectionOptions projection = plan.options().projection;
        projection.threads = plan.options().threads;
        projector.emplace(plan.grid(), projection);
    }
    for (int t = 0; t < K; ++t) {
        if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
        const BakePlan::FrameRecipes recipes = plan.recipes(t);
        const std::vector<int>& frames_read = recipes.frames_read;
        std::map<int, std::uint32_t> slot_of_frame;
        for (int frame : frames_read) slot_of_frame.emplace(frame, 0);
        const int first_frame = schedule.options().start + t;
        // Keep the frames still needed, drop the others, load the new ones.
        for (auto it = loaded.begin(); it != loaded.end();)
            it = slot_of_frame.count(it->first) ? std::next(it) : loaded.erase(it);
        std::vector<const glm::vec3*> frames;
        for (auto& [frame, slot] : slot_of_frame) {
            auto it = loaded.find(frame);
            if (it == loaded.end()) {
                std::shared_ptr<const Frame> f = input.load(frame);
                validate(frame, *f);
                it = loaded.emplace(frame, std::move(f)).first;
            }
            slot = std::uint32_t(frames.size());
            frames.push_back(it->second->data());
        }
        for (std::size_t g = 0; g < terms.size(); ++g) {
            terms[g].clear();
            for (const FrameWeight& fw : recipes.groups[g]) terms[g].push_back({slot_of_frame[fw.frame], fw.weight});
        }
        const auto slot_value = [&](const Term& term, std::size_t v) { return frames[term.slot][v]; };
        // by_offset[f - first_frame]: input frame f, for the phase voxels, which read first_frame + jK
        // (a table, so a voxel's frame costs no division by K).
        std::vector<const glm::vec3*> by_offset;
        for (const auto& [frame, slot] : slot_of_frame)
            if (frame >= first_frame) {
                by_offset.resize(std::size_t(frame - first_frame) + 1, nullptr);
                by_offset.back() = frames[slot];
            }
        const auto frame_value = [&](const FrameWeight& fw, std::size_t v) {
            return by_offset[std::size_t(fw.frame - first_frame)][v];
        };

        pool.for_each((runs.size() + runs_per_task - 1) / runs_per_task, [&](std::size_t task) {
            for (std::size_t r = task * runs_per_task; r < std::min(runs.size(), (task + 1) * runs_per_task); ++r) {
                const Run& run = runs[r];
                if (run.group == phase_group) {
                    for (std::size_t v = run.begin; v < run.end; ++v) {
                        FrameWeight parts[2];
                        const int count = phase_recipe(v, t, parts);
                        out[v] = count == 1 ? frame_value(parts[0], v) : blend(parts, count, v, frame_value);
                    }
                    continue;
                }
                const std::vector<Term>& ts = terms[run.group];
                if (ts.size() == 1 && ts[0].weight == 1.0f) {  // the blocks agree: an exact copy
                    std::memcpy(&out[run.begin], frames[ts[0].slot] + run.begin, (run.end - run.begin) * sizeof(glm::vec3));
                    continue;
                }
                if (mean.empty() && !ts.empty()) {
                    weighted_sum(ts.data(), ts.size(), frames.data(), run.begin, run.end, &out[run.begin].x);
                    continue;
                }
                for (std::size_t v = run.begin; v < run.end; ++v) out[v] = blend(ts.data(), int(ts.size()), v, slot_value);
            }
        });
        if (projector) projector->project(out);
        sink(t, out);
        if (control.progress) control.progress(t + 1, K);
    }
    // A stop asked for during the last frame's progress call is honoured too.
    if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
}

Sequence bake_sequence(FrameSource& input, const BakePlan& plan, const BakeControl& control) {
    Sequence out;
    out.grid = input.grid();
    out.fps = input.fps();
    out.frames.reserve(std::size_t(plan.frame_count()));
    bake(input, plan, [&](int, const Frame& frame) { out.frames.push_back(frame); }, control);
    return out;
}

Sequence bake_sequence(const Sequence& input, const BakeOptions& options, const BakeControl& control) {
    input.grid.validate();
    SequenceSource source(input);
    return bake_sequence(source, plan_bake(source, options, BakeControl{nullptr, control.cancel}), control);
}

}  // namespace loopfield
