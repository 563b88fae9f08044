// A flame's recorded frames and the measures of what the eye sees.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "loopfield/error.hpp"
#include "loopfield/flame.hpp"

namespace loopfield {
namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v, std::size_t begin, std::size_t end) {
    return std::accumulate(v.begin() + std::ptrdiff_t(begin), v.begin() + std::ptrdiff_t(end), 0.0) / double(end - begin);
}

// Last window's mean over the first's; the window is a period, or half the record if shorter.
double drift(const std::vector<double>& v, int period) {
    const std::size_t window = std::min(std::size_t(period), v.size() / 2);
    const double first = mean(v, 0, window), last = mean(v, v.size() - window, v.size());
    return first > 0.0 ? last / first : (last > 0.0 ? HUGE_VAL : 1.0);
}

}  // namespace

FlameRecord::FlameRecord(int period, int first, bool periodic) : period_(period), first_(first), periodic_(periodic) {
    if (period < 1) throw Error("flame: a record's period is " + std::to_string(period) + ", must be at least 1");
    if (first < 0) throw Error("flame: a record's first frame is " + std::to_string(first) + ", must be >= 0");
}

void FlameRecord::add(const FlameImage& image, double emission_height) {
    if (frames() > 0 && (image.width != previous_.width || image.height != previous_.height))
        throw Error("flame: a recorded frame of " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                    " pixels after frames of " + std::to_string(previous_.width) + " x " + std::to_string(previous_.height));
    if (frames() >= 2) {
        double sum = 0.0;
        for (std::size_t i = 0; i < image.rgb.size(); ++i) {
            const double d = double(image.rgb[i]) - 2.0 * double(previous_.rgb[i]) + double(before_.rgb[i]);
            sum += d * d;
        }
        jerk_.push_back(std::sqrt(sum / double(std::max<std::size_t>(image.rgb.size(), 1))));
    }
    brightness_.push_back(image.brightness());
    height_.push_back(emission_height);
    std::swap(before_, previous_);
    previous_ = image;
}

double FlameRecord::jerk_median() const { return median(jerk_); }

FlameMetrics measure_flame(const FlameRecord& flame, const FlameRecord& reference) {
    for (const FlameRecord* r : {&flame, &reference})
        if (r->frames() < 3)
            throw Error("flame: a record of " + std::to_string(r->frames()) + " frame(s); the measures need at least 3");
    FlameMetrics m;
    m.input_flame_jerk_median = reference.jerk_median();
    if (!(m.input_flame_jerk_median > 0.0))
        throw Error("flame: the input-driven flame's picture does not change from frame to frame; its motion is no reference");
    const auto worst = std::max_element(flame.jerk().begin(), flame.jerk().end());
    m.flame_jerk_prominence = *worst / m.input_flame_jerk_median;
    m.flame_worst_frame = int(worst - flame.jerk().begin()) + 1;
    m.flame_jerk_median = flame.jerk_median() / m.input_flame_jerk_median;
    // Jerk entry i is centred on recorded frame i + 1, at time first + i + 1. A wrap lies between
    // times K - 1 and 0 mod K; the flame answers it over the frames K - 2 ... K + 2 (the strip's).
    double seam = 0.0;
    const int K = flame.period();
    for (std::size_t i = 0; flame.periodic() && i < flame.jerk().size(); ++i) {
        const int t = (flame.first() + int(i) + 1) % K;
        if (t <= 2 || t >= K - 2) seam = std::max(seam, flame.jerk()[i]);
    }
    m.flame_seam_jerk = seam / m.input_flame_jerk_median;
    m.flame_brightness_drift = drift(flame.brightness(), flame.period());
    m.flame_height_drift = drift(flame.height(), flame.period());
    return m;
}

FlameRecord record_flame(FrameSource& velocity, bool periodic, const FlameOptions& options, const FlameRun& run,
                         int period, const FlameFrameSink& sink, const std::function<void(int, int)>& progress) {
    if (run.warmup < 0 || run.frames < 1)
        throw Error("flame: a run of " + std::to_string(run.warmup) + " warm-up and " + std::to_string(run.frames) +
                    " recorded frames; give warmup >= 0 and frames >= 1");
    if (periodic && period != velocity.frame_count())
        throw Error("flame: a loop of " + std::to_string(velocity.frame_count()) + " frames recorded with a period of " +
                    std::to_string(period));
    Flame flame(velocity, periodic, options);
    if (!periodic && run.warmup >= velocity.frame_count())
        throw Error("flame: the velocity has " + std::to_string(velocity.frame_count()) + " frames, no more than the " +
                    std::to_string(run.warmup) + " frames of warm-up");
    const FlameRenderer renderer(flame.grid(), options);
    FlameRecord record(period, run.warmup, periodic);
    FlameImage image;
    const int total = run.warmup + run.frames;
    for (int t = 0; t < run.warmup; ++t) {
        flame.advance();
        if (progress) progress(t + 1, total);
    }
    for (int recorded = 0; recorded < run.frames; ++recorded) {
        if (recorded > 0) {
            if (!flame.can_advance()) break;
            flame.advance();
        }
        renderer.render(flame, image);
        record.add(image, renderer.emission_height(flame));
        if (sink) sink(flame.frame(), image);
        if (progress) progress(run.warmup + recorded + 1, total);
    }
    return record;
}

}  // namespace loopfield
