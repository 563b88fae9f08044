#include "loopfield/schedule.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "loopfield/error.hpp"

namespace loopfield {

const char* to_string(ScheduleKind kind) {
    switch (kind) {
        case ScheduleKind::simple: return "simple";
        case ScheduleKind::crossfade: return "crossfade";
        case ScheduleKind::staggered: return "staggered";
    }
    return "?";
}

ScheduleKind parse_schedule_kind(const std::string& name) {
    for (ScheduleKind k : {ScheduleKind::simple, ScheduleKind::crossfade, ScheduleKind::staggered})
        if (name == to_string(k)) return k;
    throw Error("schedule: '" + name + "' is not one of simple, crossfade, staggered");
}

Schedule::Schedule(const ScheduleOptions& options, int block_count) : options_(options) {
    if (options_.loop < 2) throw Error("schedule: loop length K is " + std::to_string(options_.loop) + ", must be at least 2");
    if (options_.start < 0) throw Error("schedule: start frame is " + std::to_string(options_.start) + ", must be >= 0");
    if (block_count < 0) throw Error("schedule: block count is negative");
    if (options_.kind == ScheduleKind::crossfade) {
        if (options_.blend == 0) options_.blend = std::max(1, options_.loop / 2);
        if (options_.blend < 1 || options_.blend > options_.loop)
            throw Error("schedule: crossfade blend length is " + std::to_string(options_.blend) + ", must be in [1, K = " +
                        std::to_string(options_.loop) + "]");
    }
    if (options_.kind == ScheduleKind::staggered) {
        if (block_count < 1) throw Error("schedule: staggered needs at least one block");
        if (options_.step == ScheduleOptions::fit_step)
            throw Error("schedule: the step that fits the input needs the input's frame count (plan the bake with it)");
        if (!(std::isfinite(options_.step) && options_.step >= 0.0)) {
            std::ostringstream s;
            s << "schedule: step is " << options_.step << ", must be finite and >= 0";
            throw Error(s.str());
        }
        options_.seam_blend = options_.seam_blend_frames();
        if (options_.seam_blend < 0 || options_.seam_blend > options_.loop)
            throw Error("schedule: seam blend is " + std::to_string(options_.seam_blend) + " frames, must be in [0, K = " +
                        std::to_string(options_.loop) + "]");
        const std::vector<double>& times = options_.block_times;
        if (!times.empty()) {
            if (times.size() != std::size_t(block_count))
                throw Error("schedule: " + std::to_string(times.size()) + " block times for " +
                            std::to_string(block_count) + " blocks");
            for (std::size_t i = 0; i < times.size(); ++i)
                if (!(std::isfinite(times[i]) && times[i] >= (i ? times[i - 1] : 0.0) && times[i] <= 1e8)) {
                    std::ostringstream s;
                    s << "schedule: block time " << i << " is " << times[i]
                      << ", block times must be finite, >= 0 and non-decreasing";
                    throw Error(s.str());
                }
        }
        const double last_time = times.empty() ? double(block_count - 1) : times.back();
        if (options_.step * last_time > 1e8) throw Error("schedule: step x block time is implausibly large");
        phases_.resize(std::size_t(block_count));
        for (int i = 0; i < block_count; ++i) {
            const double time = times.empty() ? double(i) : times[std::size_t(i)];
            phases_[std::size_t(i)] = int(std::lround(time * options_.step));
        }
    } else {
        phases_.assign(std::size_t(block_count), 0);
    }
}

int Schedule::phase(int block) const {
    if (block < 0 || block >= block_count())
        throw Error("schedule: block " + std::to_string(block) + " out of range [0, " + std::to_string(block_count()) + ")");
    return phases_[std::size_t(block)];
}

int Schedule::block_frame(int block, long long t) const {
    if (options_.kind != ScheduleKind::staggered) return options_.start + int(positive_mod(t, options_.loop));
    const int p = phase(block);
    return options_.start + p + int(positive_mod(t - p, options_.loop));
}

std::vector<FrameWeight> Schedule::global_recipe(long long t) const {
    const int K = options_.loop;
    const int tk = int(positive_mod(t, K));
    const int s = options_.start;
    if (options_.kind == ScheduleKind::crossfade && tk < options_.blend) {
        // out(t) = w in(s + t) + (1 - w) in(s + K + t), w = t / B: out(0) = in(s + K) continues out(K-1) = in(s + K - 1),
        // and out(B) = in(s + B) continues the blend.
        const float w = float(tk) / float(options_.blend);
        if (tk == 0) return {{s + K, 1.0f}};
        return {{s + tk, w}, {s + K + tk, 1.0f - w}};
    }
    return {{s + tk, 1.0f}};
}

int Schedule::span() const {
    const int K = options_.loop;
    switch (options_.kind) {
        case ScheduleKind::simple: return K;
        case ScheduleKind::crossfade: return K + options_.blend;
        case ScheduleKind::staggered:
            return *std::max_element(phases_.begin(), phases_.end()) + K + options_.seam_blend;
    }
    return K;
}

}  // namespace loopfield
