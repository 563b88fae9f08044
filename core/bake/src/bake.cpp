#include "loopfield/bake.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>

#include <glm/geometric.hpp>

#include "loopfield/channels.hpp"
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

// The floats of a channel's values: three per velocity voxel, one per scalar voxel.
template <class Value>
constexpr std::size_t components = sizeof(Value) / sizeof(float);
const float* floats(const glm::vec3* v) { return &v->x; }
const float* floats(const float* v) { return v; }
float* floats(glm::vec3* v) { return &v->x; }
float* floats(float* v) { return v; }

void validate_values(detail::ThreadPool& pool, const Grid& grid, const Frame& frame, const std::string& what) {
    detail::validate_frame(pool, grid, frame, what);
}
void validate_values(detail::ThreadPool& pool, const Grid& grid, const ScalarFrame& frame, const std::string& what) {
    std::atomic<bool> valid{frame.size() == grid.voxel_count()};
    if (valid)
        pool.for_chunks(frame.size(), [&](std::size_t v0, std::size_t v1) {
            if (!detail::all_finite(frame.data() + v0, v1 - v0)) valid = false;
        });
    if (!valid) validate_scalar_frame(grid, frame, what);
}

// One output voxel from its recipe's input values: the weighted sum, or with keep_variance the
// mean plus the weighted sum of fluctuations over sqrt(sum of squared weights). A scalar keeps the
// sign of inputs that are all non-negative (the weights are, so only keeping the variance can cross 0).
template <class Value>
struct Blender {
    const Value* mean;  // null: plain weighted sum

    template <class Term, class Read>
    Value operator()(const Term* terms, int count, std::size_t v, const Read& value) const {
        Value acc(0.0f);
        if (!mean) {
            for (int i = 0; i < count; ++i) acc += terms[i].weight * value(terms[i], v);
            return acc;
        }
        if (count == 0) return acc;
        float w2 = 0.0f;
        bool nonnegative = true;
        for (int i = 0; i < count; ++i) {
            const Value x = value(terms[i], v);
            if constexpr (std::is_same_v<Value, float>) nonnegative = nonnegative && x >= 0.0f;
            acc += terms[i].weight * (x - mean[v]);
            w2 += terms[i].weight * terms[i].weight;
        }
        const Value out = mean[v] + acc / std::sqrt(w2);
        if constexpr (std::is_same_v<Value, float>)
            if (nonnegative) return std::max(out, 0.0f);
        return out;
    }
};

// Blender's plain weighted sum over voxels [begin, end) of one cover group, term by term over the
// run's floats: the same operations in the same order per value (0 + w0 a + w1 b ...), in loops the
// compiler vectorizes.
template <class Term, class Value>
void weighted_sum(const Term* terms, std::size_t count, const Value* const* frames, std::size_t begin,
                  std::size_t end, Value* out_values) {
    const std::size_t n = components<Value> * (end - begin);
    float* out = floats(out_values + begin);
    const float* first = floats(frames[terms[0].slot] + begin);
    const float w0 = terms[0].weight;
    for (std::size_t i = 0; i < n; ++i) out[i] = 0.0f + w0 * first[i];
    for (std::size_t k = 1; k < count; ++k) {
        const float* in = floats(frames[terms[k].slot] + begin);
        const float w = terms[k].weight;
        for (std::size_t i = 0; i < n; ++i) out[i] += w * in[i];
    }
}

// A cover group's voxels lie in runs along x, copied whole where the blocks agree. Runs are cut
// at max_run voxels, so that threads share a grid that is one group (every voxel on its own
// smooth phase) as evenly as one of many small groups; a thread takes runs_per_task at a time.
struct Run {
    std::size_t begin, end;
    std::uint32_t group;
};
constexpr std::size_t max_run = 4096, runs_per_task = 16;

std::vector<Run> cover_runs(const BakePlan& plan) {
    const std::vector<std::uint32_t>& voxel_group = plan.voxel_groups();
    std::vector<Run> runs;
    for (std::size_t v = 0; v < voxel_group.size(); ++v) {
        if (runs.empty() || runs.back().group != voxel_group[v] || runs.back().end - runs.back().begin == max_run)
            runs.push_back({v, v, voxel_group[v]});
        runs.back().end = v + 1;
    }
    return runs;
}

// Makes one channel's output frames from its source, in order of t: holds the input frames the
// current output frame reads, and (with keep_variance) the channel's per-voxel temporal mean.
template <class Source, class Value>
class ChannelBaker {
public:
    using Values = std::vector<Value>;

    // `what` names the channel's input frames in messages ("input frame", "density frame").
    ChannelBaker(Source& input, const BakePlan& plan, const std::vector<Run>& runs, detail::ThreadPool& pool,
                 const BakeControl& control, std::string what)
        : input_(input), plan_(plan), runs_(runs), pool_(pool), what_(std::move(what)),
          validated_(std::size_t(plan.required_frames()), false), terms_(plan.group_count()),
          out_(plan.grid().voxel_count()) {
        if (plan.options().keep_variance && plan.schedule().options().seam_blend > 0) mean_ = temporal_mean(control);
    }

    // Output frame t, by the recipes plan.recipes(t) gave; valid until the next call.
    Values& make(int t, const BakePlan::FrameRecipes& recipes) {
        const Schedule& schedule = plan_.schedule();
        const std::vector<float>& voxel_phase = plan_.voxel_phases();
        const std::uint32_t phase_group = plan_.phase_group();
        const Blender<Value> blend{mean_.empty() ? nullptr : mean_.data()};
        std::map<int, std::uint32_t> slot_of_frame;
        for (int frame : recipes.frames_read) slot_of_frame.emplace(frame, 0);
        const int first_frame = schedule.options().start + t;
        // Keep the frames still needed, drop the others, load the new ones.
        for (auto it = loaded_.begin(); it != loaded_.end();)
            it = slot_of_frame.count(it->first) ? std::next(it) : loaded_.erase(it);
        std::vector<const Value*> frames;
        for (auto& [frame, slot] : slot_of_frame) {
            auto it = loaded_.find(frame);
            if (it == loaded_.end()) it = loaded_.emplace(frame, load(frame)).first;
            slot = std::uint32_t(frames.size());
            frames.push_back(it->second->data());
        }
        for (std::size_t g = 0; g < terms_.size(); ++g) {
            terms_[g].clear();
            for (const FrameWeight& fw : recipes.groups[g]) terms_[g].push_back({slot_of_frame[fw.frame], fw.weight});
        }
        const auto slot_value = [&](const Term& term, std::size_t v) { return frames[term.slot][v]; };
        // by_offset[f - first_frame]: input frame f, for the phase voxels, which read first_frame + jK
        // (a table, so a voxel's frame costs no division by K).
        std::vector<const Value*> by_offset;
        for (const auto& [frame, slot] : slot_of_frame)
            if (frame >= first_frame) {
                by_offset.resize(std::size_t(frame - first_frame) + 1, nullptr);
                by_offset.back() = frames[slot];
            }
        const auto frame_value = [&](const FrameWeight& fw, std::size_t v) {
            return by_offset[std::size_t(fw.frame - first_frame)][v];
        };

        pool_.for_each((runs_.size() + runs_per_task - 1) / runs_per_task, [&](std::size_t task) {
            for (std::size_t r = task * runs_per_task; r < std::min(runs_.size(), (task + 1) * runs_per_task); ++r) {
                const Run& run = runs_[r];
                if (run.group == phase_group) {
                    for (std::size_t v = run.begin; v < run.end; ++v) {
                        FrameWeight parts[2];
                        const int count = schedule.phase_recipe(double(voxel_phase[v]), t, parts);
                        out_[v] = count == 1 ? frame_value(parts[0], v) : blend(parts, count, v, frame_value);
                    }
                    continue;
                }
                const std::vector<Term>& ts = terms_[run.group];
                if (ts.size() == 1 && ts[0].weight == 1.0f) {  // the blocks agree: an exact copy
                    std::memcpy(&out_[run.begin], frames[ts[0].slot] + run.begin, (run.end - run.begin) * sizeof(Value));
                    continue;
                }
                if (mean_.empty() && !ts.empty()) {
                    weighted_sum(ts.data(), ts.size(), frames.data(), run.begin, run.end, out_.data());
                    continue;
                }
                for (std::size_t v = run.begin; v < run.end; ++v) out_[v] = blend(ts.data(), int(ts.size()), v, slot_value);
            }
        });
        return out_;
    }

private:
    // A recipe term as (slot in the frames read, weight).
    struct Term {
        std::uint32_t slot;
        float weight;
    };

    // Each input frame is validated the first time it is read (a frame is read again when an output
    // frame needs it after others did not), on the pool's threads.
    std::shared_ptr<const Values> load(int index) {
        std::shared_ptr<const Values> frame = input_.load(index);
        if (!validated_[std::size_t(index)]) {
            validate_values(pool_, plan_.grid(), *frame, what_ + " " + std::to_string(index));
            validated_[std::size_t(index)] = true;
        }
        return frame;
    }

    // Per voxel, the mean over the input frames the plan reads: the centre about which
    // keep_variance scales blended fluctuations.
    Values temporal_mean(const BakeControl& control) {
        const std::size_t voxels = plan_.grid().voxel_count();
        const int first = plan_.schedule().options().start, count = plan_.schedule().span();
        using Sum = std::conditional_t<std::is_same_v<Value, float>, double, glm::dvec3>;
        std::vector<Sum> sum(voxels, Sum(0.0));
        for (int f = first; f < first + count; ++f) {
            if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
            const std::shared_ptr<const Values> frame = load(f);
            pool_.for_chunks(voxels, [&](std::size_t v0, std::size_t v1) {
                for (std::size_t v = v0; v < v1; ++v) sum[v] += Sum((*frame)[v]);
            });
        }
        Values mean(voxels);
        for (std::size_t v = 0; v < voxels; ++v) mean[v] = Value(sum[v] / double(count));
        return mean;
    }

    Source& input_;
    const BakePlan& plan_;
    const std::vector<Run>& runs_;
    detail::ThreadPool& pool_;
    std::string what_;
    std::vector<bool> validated_;
    Values mean_;
    std::vector<std::vector<Term>> terms_;
    std::map<int, std::shared_ptr<const Values>> loaded_;  // input frames the current output frame reads
    Values out_;
};

// `what`: "input", or "channel density".
void check_input(const std::string& what, const Grid& grid, int frame_count, const BakePlan& plan) {
    if (grid != plan.grid())
        throw Error("bake: " + what + " grid (" + describe(grid) + ") differs from the plan's (" + describe(plan.grid()) + ")");
    if (frame_count < plan.required_frames())
        throw Error("bake: the plan needs " + std::to_string(plan.required_frames()) + " input frames (start " +
                    std::to_string(plan.schedule().options().start) + " + span " + std::to_string(plan.schedule().span()) +
                    "), the " + what + " has " + std::to_string(frame_count));
}

}  // namespace

void validate_scalar_frame(const Grid& grid, const ScalarFrame& frame, const std::string& what) {
    if (frame.size() != grid.voxel_count())
        throw Error(what + ": has " + std::to_string(frame.size()) + " voxels, the grid has " +
                    std::to_string(grid.voxel_count()) + " (" + describe(grid) + ")");
    for (std::size_t i = 0; i < frame.size(); ++i) {
        if (std::isfinite(frame[i])) continue;
        const std::size_t nx = std::size_t(grid.dims.x), ny = std::size_t(grid.dims.y);
        std::ostringstream s;
        s << what << ": voxel (" << i % nx << ", " << (i / nx) % ny << ", " << i / (nx * ny) << ") is " << frame[i]
          << "; values must be finite";
        throw Error(s.str());
    }
}

ScalarFramesSource::ScalarFramesSource(std::string name, const Grid& grid, std::vector<ScalarFrame> frames)
    : name_(std::move(name)), grid_(grid), frames_(std::make_shared<const std::vector<ScalarFrame>>(std::move(frames))) {
    grid_.validate();
    if (frames_->empty()) throw Error("channel " + name_ + ": no frames");
}

std::shared_ptr<const ScalarFrame> ScalarFramesSource::load(int index) {
    if (index < 0 || index >= frame_count())
        throw Error("channel " + name_ + ": frame " + std::to_string(index) + " is outside [0, " +
                    std::to_string(frame_count()) + ")");
    return {frames_, &(*frames_)[std::size_t(index)]};  // shares ownership of all the frames
}

void bake(FrameSource& velocity, const std::vector<ScalarSource*>& scalars, const BakePlan& plan,
          const ChannelSink& sink, const BakeControl& control) {
    check_input("input", velocity.grid(), velocity.frame_count(), plan);
    for (const ScalarSource* s : scalars) {
        if (!s) throw Error("bake: a scalar channel is null");
        check_input("channel " + s->name(), s->grid(), s->frame_count(), plan);
    }
    if (!sink) throw Error("bake: no frame sink given");

    const int K = plan.frame_count();
    detail::ThreadPool pool(plan.options().threads);  // one set of threads for every output frame
    const std::vector<Run> runs = cover_runs(plan);
    ChannelBaker<FrameSource, glm::vec3> velocity_baker(velocity, plan, runs, pool, control, "input frame");
    std::vector<std::unique_ptr<ChannelBaker<ScalarSource, float>>> scalar_bakers;
    for (ScalarSource* s : scalars)
        scalar_bakers.push_back(
            std::make_unique<ChannelBaker<ScalarSource, float>>(*s, plan, runs, pool, control, s->name() + " frame"));

    std::optional<DivergenceProjector> projector;
    if (plan.options().project) {
        ProjectionOptions projection = plan.options().projection;
        projection.threads = plan.options().threads;
        projector.emplace(plan.grid(), projection);
    }
    std::vector<const ScalarFrame*> scalar_frames(scalars.size());
    for (int t = 0; t < K; ++t) {
        if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
        const BakePlan::FrameRecipes recipes = plan.recipes(t);
        Frame& out = velocity_baker.make(t, recipes);
        if (projector) projector->project(out);
        for (std::size_t c = 0; c < scalar_bakers.size(); ++c) scalar_frames[c] = &scalar_bakers[c]->make(t, recipes);
        sink(t, out, scalar_frames);
        if (control.progress) control.progress(t + 1, K);
    }
    // A stop asked for during the last frame's progress call is honoured too.
    if (control.cancel && control.cancel->load()) throw Cancelled("bake cancelled");
}

void bake(FrameSource& input, const BakePlan& plan, const FrameSink& sink, const BakeControl& control) {
    if (!sink) throw Error("bake: no frame sink given");
    bake(input, {}, plan, [&](int t, const Frame& frame, const std::vector<const ScalarFrame*>&) { sink(t, frame); },
         control);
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
