// `loopfield sample LOOP.lfld --t T --points "x,y,z ..." | --points-file pts.npy [--out v.npy] [--json]`:
// the baked loop's velocity at world points, through the library's Sampler.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/points.hpp"
#include "loopfield/sampler.hpp"
#include "open_asset.hpp"
#include "option_checks.hpp"

namespace loopfield::cli {
namespace {

struct SampleArgs {
    std::string asset;
    double t = 0.0;
    std::string points;
    std::string points_file;
    std::string out;
    std::string border = "clamp";
    bool json = false;
};

void run_sample(const SampleArgs& a) {
    if (a.points.empty() == a.points_file.empty())
        throw UsageError("sample: give --points \"x,y,z x,y,z ...\" or --points-file POINTS.npy (one of them)");
    if (!a.out.empty() && io::lower_extension(a.out) != "npy")
        throw UsageError("sample: --out " + a.out + " must end in .npy");
    if (!a.out.empty() && a.json) throw UsageError("sample: give --out or --json, not both");
    const std::vector<glm::dvec3> points =
        a.points_file.empty() ? parse_points_option("--points", a.points) : io::read_points_npy(a.points_file);

    SamplerOptions options;
    options.border = a.border == "zero" ? Border::zero : Border::clamp;
    Sampler sampler(open_asset("sample", a.asset), options);
    std::vector<glm::vec3> velocities;
    velocities.reserve(points.size());
    for (const glm::dvec3& p : points) velocities.push_back(sampler.sample(a.t, p));

    if (!a.out.empty()) {
        io::write_vectors_npy(a.out, velocities);
        std::printf("wrote   %s: %zu velocities at t = %g (shape (%zu, 3) float32)\n", a.out.c_str(), velocities.size(),
                    a.t, velocities.size());
        return;
    }
    if (a.json) {
        nlohmann::json j = {{"asset", a.asset}, {"t", a.t}, {"border", a.border}, {"points", nlohmann::json::array()},
                            {"velocities", nlohmann::json::array()}};
        for (std::size_t i = 0; i < points.size(); ++i) {
            j["points"].push_back({points[i].x, points[i].y, points[i].z});
            j["velocities"].push_back({velocities[i].x, velocities[i].y, velocities[i].z});
        }
        std::printf("%s\n", j.dump().c_str());  // one line: N points make N entries, not 8 N lines
        return;
    }
    // x y z vx vy vz, one point a line; %.9g gives each float32 back exactly.
    for (std::size_t i = 0; i < points.size(); ++i)
        std::printf("%.9g %.9g %.9g %.9g %.9g %.9g\n", points[i].x, points[i].y, points[i].z, velocities[i].x,
                    velocities[i].y, velocities[i].z);
}

void add_sample_command(CLI::App& app) {
    auto args = std::make_shared<SampleArgs>();
    CLI::App* cmd = app.add_subcommand("sample", "Print a baked loop's velocity at world points (for scripts and debugging)");
    cmd->footer("Example:\n  loopfield sample loop.lfld --t 12.5 --points \"0.5,0.5,1 0.5,0.5,2\"\n"
                "  loopfield sample loop.lfld --t 0 --points-file points.npy --out velocities.npy\n"
                "Prints one line per point: x y z vx vy vz (world units, velocities per second).");
    cmd->add_option("ASSET", args->asset, "The baked loop (.lfld)")->required();
    cmd->add_option("-t,--t,--time", args->t, "Time in frames (any real; the loop wraps it: t and t + K agree)")
        ->required()
        ->check(finite_number());
    cmd->add_option("--points", args->points, "World points \"x,y,z x,y,z ...\"");
    cmd->add_option("--points-file", args->points_file, "World points as an (N, 3) float32 or float64 .npy");
    cmd->add_option("--out", args->out, "Write the velocities as an (N, 3) float32 .npy instead of printing them");
    cmd->add_option("--border", args->border,
                    "Outside the grid's box: clamp (the nearest voxel-centre value) or zero")
        ->check(CLI::IsMember({"clamp", "zero"}))
        ->capture_default_str();
    cmd->add_flag("--json", args->json, "Print one JSON object: {asset, t, border, points, velocities}");
    cmd->callback([args] { run_sample(*args); });
}

const CommandRegistrar sample_registrar{"sample", add_sample_command};

}  // namespace
}  // namespace loopfield::cli
