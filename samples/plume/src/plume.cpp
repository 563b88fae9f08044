// The plume's public entry points: parameter validation, the simulation driver, the quasi-stationary
// rule and the JSON records.
#include "loopfield/plume.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "loopfield/error.hpp"

namespace loopfield {
namespace plume {

namespace {

constexpr int kSolverVersion = 1;  // bump when results change for equal parameters (keys caches)

[[noreturn]] void reject(const std::string& field, double value, const std::string& rule) {
    std::ostringstream s;
    s << "plume parameter " << field << " = " << value << ": " << rule;
    throw Error(s.str());
}

void require_finite_nonnegative(const std::string& field, double value) {
    if (!(std::isfinite(value) && value >= 0.0)) reject(field, value, "must be finite and >= 0");
}
void require_finite_positive(const std::string& field, double value) {
    if (!(std::isfinite(value) && value > 0.0)) reject(field, value, "must be finite and > 0");
}
void require_in(const std::string& field, double value, double lo, double hi, bool lo_open) {
    const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
    if (!ok) {
        std::ostringstream s;
        s << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
        reject(field, value, s.str());
    }
}

const char* advection_name(Advection a) {
    return a == Advection::maccormack ? "maccormack" : "semi_lagrangian";
}

}  // namespace

void validate(const PlumeParams& p) {
    const char* axis[3] = {"dims.x", "dims.y", "dims.z"};
    for (int a = 0; a < 3; ++a)
        if (p.dims[a] < 8) reject(axis[a], p.dims[a], "must be at least 8 voxels");
    if (double(p.dims.x) * p.dims.y * p.dims.z > 512.0 * 512.0 * 512.0)
        reject("dims (voxel count)", double(p.dims.x) * p.dims.y * p.dims.z, "must be at most 512^3");
    require_finite_positive("voxel_size", p.voxel_size);
    if (p.frames < 1) reject("frames", p.frames, "must be at least 1");
    require_finite_positive("fps", p.fps);
    require_finite_nonnegative("buoyancy", p.buoyancy);
    require_finite_nonnegative("smoke_weight", p.smoke_weight);
    require_finite_nonnegative("cooling", p.cooling);
    require_finite_nonnegative("smoke_fade", p.smoke_fade);
    require_finite_nonnegative("vorticity", p.vorticity);
    require_finite_nonnegative("drag", p.drag);
    if (p.advection != Advection::maccormack && p.advection != Advection::semi_lagrangian)
        reject("advection", double(int(p.advection)), "must be maccormack or semi_lagrangian");
    require_in("source_radius", p.source_radius, 0.0, 0.5, true);
    require_in("source_height", p.source_height, 0.0, 0.5, true);
    require_finite_nonnegative("source_temperature", p.source_temperature);
    require_finite_nonnegative("source_density", p.source_density);
    require_finite_nonnegative("source_speed", p.source_speed);
    require_in("turbulence", p.turbulence, 0.0, 1.0, false);
    require_finite_positive("noise_scale", p.noise_scale);
    require_finite_positive("noise_period", p.noise_period);
    require_finite_positive("max_cfl", p.max_cfl);
    if (p.max_substeps < 1) reject("max_substeps", p.max_substeps, "must be at least 1");
    require_in("pcg_tolerance", p.pcg_tolerance, 0.0, 0.1, true);
    if (p.pcg_max_iterations < 1) reject("pcg_max_iterations", p.pcg_max_iterations, "must be at least 1");
    if (!(std::isfinite(p.fluctuation_window) && p.fluctuation_window >= 1.0))
        reject("fluctuation_window", p.fluctuation_window, "must be finite and >= 1 frame");
    if (p.threads < 0) reject("threads", p.threads, "must be >= 0 (0 = all hardware threads)");
    // The disc must hold at least the voxel nearest the centre.
    const double radius_voxels = p.source_radius * std::min(p.dims.x, p.dims.y);
    const double nearest = std::hypot(p.dims.x % 2 ? 0.0 : 0.5, p.dims.y % 2 ? 0.0 : 0.5);
    if (radius_voxels < nearest)
        reject("source_radius", p.source_radius,
               "the source disc of " + std::to_string(radius_voxels) + " voxels holds no voxel centre");
}

PlumeResult simulate(const PlumeParams& params,
                     const std::function<void(int done, int total, const FrameStats&)>& progress) {
    Solver solver(params);
    PlumeResult result;
    result.sequence.grid = solver.grid();
    result.sequence.fps = params.fps;
    result.sequence.frames.reserve(std::size_t(params.frames));
    result.stats.reserve(std::size_t(params.frames));
    for (int f = 0; f < params.frames; ++f) {
        result.stats.push_back(solver.advance_frame());
        result.sequence.frames.push_back(solver.velocity());
        if (progress) progress(f + 1, params.frames, result.stats.back());
    }
    return result;
}

int quasi_stationary_start(const std::vector<FrameStats>& stats) {
    if (stats.empty()) throw Error("quasi_stationary_start: no frame statistics given");
    const int count = int(stats.size());
    constexpr int kHalfWindow = 4;         // the 9-frame smoothing window of the documented rule
    constexpr double kBand = 0.15;         // within 15 % of the late-run mean
    const int late = std::max(1, count / 4);
    double late_mean = 0.0;
    for (int f = count - late; f < count; ++f) late_mean += stats[std::size_t(f)].mean_speed;
    late_mean /= late;
    const auto smoothed = [&](int f) {
        const int lo = std::max(0, f - kHalfWindow), hi = std::min(count - 1, f + kHalfWindow);
        double s = 0.0;
        for (int g = lo; g <= hi; ++g) s += stats[std::size_t(g)].mean_speed;
        return s / (hi - lo + 1);
    };
    int start = count;
    for (int f = count - 1; f >= 0; --f) {
        if (std::abs(smoothed(f) - late_mean) > kBand * late_mean) break;
        start = f;
    }
    return std::min(start, count - 1);
}

std::string to_json(const PlumeParams& p) {
    nlohmann::ordered_json j;
    j["solver"] = "loopfield plume";
    j["solver_version"] = kSolverVersion;
    j["grid"] = "MAC (staggered), output averaged to voxel centres, world units per second";
    j["boundaries"] = "closed side walls and floor (free slip), open top (pressure 0)";
    j["dims"] = {p.dims.x, p.dims.y, p.dims.z};
    j["voxel_size"] = p.voxel_size;
    j["frames"] = p.frames;
    j["fps"] = p.fps;
    j["seed"] = p.seed;
    j["buoyancy"] = p.buoyancy;
    j["smoke_weight"] = p.smoke_weight;
    j["cooling"] = p.cooling;
    j["smoke_fade"] = p.smoke_fade;
    j["vorticity"] = p.vorticity;
    j["drag"] = p.drag;
    j["advection"] = advection_name(p.advection);
    j["source_radius"] = p.source_radius;
    j["source_height"] = p.source_height;
    j["source_temperature"] = p.source_temperature;
    j["source_density"] = p.source_density;
    j["source_speed"] = p.source_speed;
    j["turbulence"] = p.turbulence;
    j["noise_scale"] = p.noise_scale;
    j["noise_period"] = p.noise_period;
    j["max_cfl"] = p.max_cfl;
    j["max_substeps"] = p.max_substeps;
    j["pcg_tolerance"] = p.pcg_tolerance;
    j["pcg_max_iterations"] = p.pcg_max_iterations;
    j["fluctuation_window"] = p.fluctuation_window;
    // threads is left out on purpose: results do not depend on it.
    return j.dump(2);
}

std::string to_json(const std::vector<FrameStats>& stats) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const FrameStats& s : stats) {
        nlohmann::ordered_json j;
        j["frame"] = s.frame;
        j["time"] = s.time;
        j["substeps"] = s.substeps;
        j["mean_speed"] = s.mean_speed;
        j["max_speed"] = s.max_speed;
        j["kinetic_energy"] = s.kinetic_energy;
        j["fluctuation_energy"] = s.fluctuation_energy;
        j["divergence_rel"] = s.divergence_rel;
        j["centered_divergence_rel"] = s.centered_divergence_rel;
        j["gradient_rms"] = s.gradient_rms;
        j["pcg_iterations"] = s.pcg_iterations;
        j["pcg_residual"] = s.pcg_residual;
        j["smoke"] = s.smoke;
        j["smoke_injected"] = s.smoke_injected;
        j["max_temperature"] = s.max_temperature;
        j["top_outflow"] = s.top_outflow;
        list.push_back(j);
    }
    return list.dump(1);
}

}  // namespace plume
}  // namespace loopfield
