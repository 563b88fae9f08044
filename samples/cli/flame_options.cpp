#include "flame_options.hpp"

#include <cstdio>

#include "commands.hpp"
#include "loopfield/error.hpp"
#include "option_checks.hpp"

namespace loopfield::cli {

void add_flame_options(CLI::App& cmd, FlameArgs& a, bool on) {
    a.enabled = on;
    if (on)
        cmd.add_flag("--flame,!--no-flame", a.enabled, "The flame the loop drives (flame.gif, the strip, the measures)")
            ->capture_default_str();
    else
        cmd.add_flag("--flame", a.enabled, "Also the flame the loop drives, and its measures");
    cmd.add_option("--flame-periods", a.periods, "Loop periods of the flame recorded, after one of warm-up")
        ->check(whole_number_at_least(1))
        ->capture_default_str();
    cmd.add_option("--emitter", a.emitter, "The flame's emitter centre x,y,z in world units (default: the flow line's first point)");
    cmd.add_option("--emitter-radius", a.radius, "Its radius in world units (default: half a block side)")
        ->check(number_above(0.0));
    cmd.add_option("--emitter-height", a.height, "Its height: an upright cylinder, a disc source (default: a sphere)")
        ->check(number_at_least(0.0));
    cmd.add_option("--cooling", a.options.cooling, "The flame's temperature decays as exp(-cooling t), 1/s")
        ->check(number_at_least(0.0))
        ->capture_default_str();
    cmd.add_option("--smoke-fade", a.options.smoke_fade, "Its smoke decays as exp(-fade t), 1/s")
        ->check(number_at_least(0.0))
        ->capture_default_str();
    cmd.add_option("--exposure", a.options.exposure, "The flame's exposure (1: the emitter's core shows at 0.8 of white)")
        ->check(number_above(0.0))
        ->capture_default_str();
    cmd.add_option("--smoke-opacity", a.options.smoke_opacity,
                   "Optical depth of smoke 1 across the emitter's diameter")
        ->check(number_at_least(0.0))
        ->capture_default_str();
}

FlameOptions resolve_flame(const FlameArgs& a, FrameSource& loop, const std::string& provenance_json, int axis,
                           int threads) {
    FlameOptions o = a.options;
    o.axis = axis;
    o.threads = threads;
    const FlameEmitter auto_emitter = a.emitter.empty() || a.radius <= 0.0 ? default_flame_emitter(loop, provenance_json)
                                                                           : FlameEmitter{};
    if (a.emitter.empty()) {
        o.emitter.centre = auto_emitter.centre;
    } else {
        const std::vector<glm::dvec3> p = parse_points_option("--emitter", a.emitter);
        if (p.size() != 1) throw UsageError("--emitter: '" + a.emitter + "' is not one point x,y,z");
        o.emitter.centre = p.front();
    }
    o.emitter.radius = a.radius > 0.0 ? a.radius : auto_emitter.radius;
    o.emitter.height = a.height;
    o.substeps = flame_substeps(loop, o);  // every flame compared with this one takes the same steps
    o.validate();
    return o;
}

void print_flame_table(const std::vector<std::pair<std::string, FlameMetrics>>& rows) {
    std::printf("%-24s %8s %8s %8s %8s %8s\n", "flame, over input", "jerk", "seam", "jerk", "bright", "height");
    std::printf("%-24s %8s %8s %8s %8s %8s\n", "", "promin", "jerk", "median", "drift", "drift");
    for (const auto& [name, m] : rows) {
        char seam[16] = "       -";  // a flame played once has no loop point
        if (m.flame_seam_jerk > 0.0) std::snprintf(seam, sizeof seam, "%8.3f", m.flame_seam_jerk);
        std::printf("%-24s %8.3f %s %8.3f %8.3f %8.3f\n", name.c_str(), m.flame_jerk_prominence, seam,
                    m.flame_jerk_median, m.flame_brightness_drift, m.flame_height_drift);
    }
}

}  // namespace loopfield::cli
