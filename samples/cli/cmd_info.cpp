// `loopfield info PATH`: what an asset or any input holds, as text or JSON.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "input.hpp"
#include "loopfield/asset.hpp"
#include "loopfield/error.hpp"
#include "loopfield/provenance.hpp"
#include "loopfield/field.hpp"
#include "loopfield/io/frame_files.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif

namespace loopfield::cli {
namespace {

struct InfoArgs {
    InputOptions input;
    bool verify = false;
    bool json = false;
};

#ifdef LOOPFIELD_HAVE_OPENVDB
// The grids of a VDB cache's first file, and the one the reader takes as the velocity.
struct VdbGrids {
    std::string file;
    std::string velocity;
    std::vector<io::VdbGridInfo> grids;
};

VdbGrids list_grids(const io::VdbFrameSource& vdb) {
    const std::string& file = vdb.report().files.front();
    return {file, vdb.report().grid_name, io::list_vdb_grids(file)};
}

nlohmann::json grids_json(const VdbGrids& listing) {
    nlohmann::json grids = nlohmann::json::array();
    for (const io::VdbGridInfo& g : listing.grids) {
        const io::VoxelBox& b = g.active;
        grids.push_back({{"name", g.name},
                         {"value_type", g.value_type},
                         {"class", g.grid_class},
                         {"active_voxels", g.active_voxels},
                         {"active_box", b.empty() ? nlohmann::json(nullptr)
                                                  : nlohmann::json{{"min", {b.min.x, b.min.y, b.min.z}},
                                                                   {"max", {b.max.x, b.max.y, b.max.z}}}},
                         {"velocity", g.name == listing.velocity}});
    }
    return {{"file", listing.file}, {"grids", grids}};
}

void print_grids(const VdbGrids& listing) {
    std::printf("grids       %zu in %s (* the one read as the velocity)\n", listing.grids.size(),
                std::filesystem::path(listing.file).filename().c_str());
    for (const io::VdbGridInfo& g : listing.grids)
        std::printf("          %s %-12s %s, %s, %lld active voxels, box %s\n", g.name == listing.velocity ? "*" : " ",
                    g.name.c_str(), g.value_type.c_str(), g.grid_class.c_str(), static_cast<long long>(g.active_voxels),
                    g.active.describe().c_str());
}
#endif

// An input sequence: its grid, frames, rate and the speeds it holds (every frame read once).
void run_input_info(const InfoArgs& a) {
    const std::unique_ptr<FrameSource> source = open_input(a.input).source;
    const Grid& g = source->grid();
    double lo = INFINITY, hi = 0.0, sum2 = 0.0;
    auto progress = std::make_unique<Progress>("read");
    for (int i = 0; i < source->frame_count(); ++i) {
        const std::shared_ptr<const Frame> frame = source->load(i);
        validate_frame(g, *frame, a.input.path + ": frame " + std::to_string(i));
        for (const glm::vec3& v : *frame) {
            const double s2 = double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z;
            lo = std::min(lo, s2);
            hi = std::max(hi, s2);
            sum2 += s2;
        }
        progress->update(i + 1, source->frame_count());
    }
    progress.reset();
    const double count = double(g.voxel_count()) * source->frame_count();
    const double min_speed = std::sqrt(lo), max_speed = std::sqrt(hi), rms_speed = std::sqrt(sum2 / count);
    const std::string format = io::input_format(a.input.path, a.input.read);
#ifdef LOOPFIELD_HAVE_OPENVDB
    const auto* vdb = dynamic_cast<const io::VdbFrameSource*>(source.get());
    const VdbGrids vdb_grids = vdb ? list_grids(*vdb) : VdbGrids{};
#endif
    if (a.json) {
        nlohmann::json j = {{"path", a.input.path},
                                  {"format", format},
                                  {"dims", {g.dims.x, g.dims.y, g.dims.z}},
                                  {"origin", {g.origin.x, g.origin.y, g.origin.z}},
                                  {"voxel_size", g.voxel_size},
                                  {"frames", source->frame_count()},
                                  {"fps", source->fps()},
                                  {"speed", {{"min", min_speed}, {"max", max_speed}, {"rms", rms_speed}}}};
#ifdef LOOPFIELD_HAVE_OPENVDB
        if (vdb) j["vdb"] = grids_json(vdb_grids);
#endif
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    std::printf("input       %s (%s)\n", a.input.path.c_str(), format.c_str());
    std::printf("grid        %s\n", describe(g).c_str());
    std::printf("frames      %d at %g fps (%.3f s)\n", source->frame_count(), source->fps(),
                source->frame_count() / source->fps());
    std::printf("speed       %.4g .. %.4g, rms %.4g (world units per second)\n", min_speed, max_speed, rms_speed);
#ifdef LOOPFIELD_HAVE_OPENVDB
    if (vdb) print_grids(vdb_grids);
#endif
}

// The bake a person wants to know about: what it read, its schedule, its blocks and flow line. The
// whole record (every block's box and phase) is in --json.
void print_provenance(const Field& f, const std::string& path) {
    Provenance p;
    try {
        p = parse_provenance(f.provenance_json(), path);
    } catch (const Error&) {
        std::printf("provenance  %zu bytes of JSON another tool wrote (--json shows it)\n", f.provenance_json().size());
        return;
    }
    if (p.tool.empty() && p.schedule.empty()) {
        std::printf("provenance  none recorded\n");
        return;
    }
    std::printf("baked by    %s from %s (%d frames at %g fps)\n", p.tool.empty() ? "an unknown tool" : p.tool.c_str(),
                p.input_name.empty() ? "an unnamed input" : p.input_name.c_str(), p.input_frames, p.input_fps);
    std::printf("schedule    %s, K = %d, start %d, reads %d input frames", p.schedule.c_str(), p.loop, p.start,
                p.required_frames);
    if (p.schedule == "crossfade") std::printf(", blend %d", p.blend);
    if (p.staggered()) std::printf(", step %.3g, phases %s", p.step, p.phase.c_str());
    std::printf("\n");
    if (p.staggered()) {
        const glm::dvec3 a = p.flowline.points.front(), b = p.flowline.points.back();
        int lo = 0, hi = 0;
        if (!p.phases.empty()) {
            lo = *std::min_element(p.phases.begin(), p.phases.end());
            hi = *std::max_element(p.phases.begin(), p.phases.end());
        }
        std::printf("blocks      %d of %d voxels, %s along a flow line of %zu points from (%g, %g, %g) to (%g, %g, %g); "
                    "phases %d..%d\n",
                    p.block_count, p.block_size, p.placement.c_str(), p.flowline.points.size(), a.x, a.y, a.z, b.x, b.y,
                    b.z, lo, hi);
        const double share = 100.0 * double(p.uncovered_voxels) / double(std::max<std::size_t>(f.grid().voxel_count(), 1));
        std::printf("overlap     %s, fill %s, seam blend %d%s; %llu voxels (%.1f %%) outside every block\n",
                    p.overlap.c_str(), p.fill.c_str(), p.seam_blend, p.keep_variance ? ", keeping variance" : "",
                    static_cast<unsigned long long>(p.uncovered_voxels), share);
    }
    if (!p.projection.empty()) std::printf("projection  divergence-free frames, faces %s\n", p.projection.c_str());
    std::printf("            every block's box and phase: loopfield info %s --json\n", path.c_str());
}

void run_info(const InfoArgs& a) {
    if (io::lower_extension(a.input.path) != "lfld") {
        if (a.verify) throw UsageError("info: --verify applies to .lfld assets, not " + a.input.path);
        run_input_info(a);
        return;
    }
    const std::string& path = a.input.path;
    const auto f = Field::open(path);
    if (a.verify) f->verify();
    const Field::UnitCounts units = f->unit_counts();
    const asset::FormatVersion version = f->format_version();
    const std::string format = std::to_string(version.major) + "." + std::to_string(version.minor);
    const glm::ivec3 b = f->brick_counts();
    if (a.json) {
        const nlohmann::json j = {
            {"path", path},
            {"format", format},
            {"dims", {f->grid().dims.x, f->grid().dims.y, f->grid().dims.z}},
            {"origin", {f->grid().origin.x, f->grid().origin.y, f->grid().origin.z}},
            {"voxel_size", f->grid().voxel_size},
            {"frames", f->frame_count()},
            {"fps", f->fps()},
            {"codec", codec_name(f->codec())},
            {"tolerance", f->tolerance()},
            {"max_speed", f->max_speed()},
            {"max_rel_error", f->max_rel_error()},
            {"rms_rel_error", f->rms_rel_error()},
            {"brick", f->brick()},
            {"frames_per_group", f->frames_per_group()},
            {"units", {{"total", f->unit_count()}, {"coded", units.coded}, {"constant", units.constant}, {"exact", units.exact}}},
            {"bytes", f->byte_size()},
            {"dense_bytes", f->dense_bytes()},
            {"ratio", f->compression_ratio()},
            {"verified", a.verify},
            {"provenance", nlohmann::json::parse(f->provenance_json())}};
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    const Grid& g = f->grid();
    std::printf("file        %s (%zu bytes, format %s)\n", path.c_str(), f->byte_size(), format.c_str());
    std::printf("grid        %s\n", describe(g).c_str());
    std::printf("bounds      (%g, %g, %g) .. (%g, %g, %g)\n", f->bounds_min().x, f->bounds_min().y, f->bounds_min().z,
                f->bounds_max().x, f->bounds_max().y, f->bounds_max().z);
    std::printf("loop        K = %d frames at %g fps (%.3f s)\n", f->frame_count(), f->fps(), f->duration_seconds());
    if (codec_is_lossy(f->codec()))
        std::printf("codec       %s, tolerance %g (%.3g %%)\n", codec_name(f->codec()), f->tolerance(), f->tolerance() * 100);
    else
        std::printf("codec       %s (lossless%s)\n", codec_name(f->codec()), f->codec() == Codec::half ? " up to float16 rounding" : "");
    std::printf("error       max %.3e, rms %.3e (relative to the largest speed %g)\n", f->max_rel_error(),
                f->rms_rel_error(), f->max_speed());
    std::printf("units       %zu = %d x %d x %d bricks of %d^3 x %d groups of %d frames: %zu coded, %zu constant, %zu exact\n",
                f->unit_count(), b.x, b.y, b.z, f->brick(), f->group_count(), f->frames_per_group(), units.coded,
                units.constant, units.exact);
    std::printf("size        %zu bytes for %zu dense float32 bytes: ratio %.1f\n", f->byte_size(), f->dense_bytes(),
                f->compression_ratio());
    print_provenance(*f, path);
    if (a.verify) std::printf("verified    every unit's checksum and decode\n");
}

void add_info_command(CLI::App& app) {
    auto args = std::make_shared<InfoArgs>();
    CLI::App* cmd = app.add_subcommand("info", "Print what a baked .lfld asset or an input sequence holds");
    cmd->footer("Examples:\n"
                "  loopfield info cache/ --json\n"
                "  loopfield info loop.lfld --verify\n"
                "A VDB cache also lists the grids of its first file and marks the one read as the velocity.");
    add_input_options(*cmd, args->input, "PATH", "An .lfld asset, or input frames");
    cmd->add_flag("--verify", args->verify, "An .lfld asset: also check every unit's checksum and decode it");
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->callback([args] { run_info(*args); });
}

const CommandRegistrar info_registrar{"info", add_info_command};

}  // namespace
}  // namespace loopfield::cli
