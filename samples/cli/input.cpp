#include "input.hpp"

#include <iostream>

#include "loopfield/error.hpp"
#include "loopfield/io/input.hpp"
#include "option_checks.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB
#include "loopfield/io/vdb.hpp"
#endif

namespace loopfield::cli {
namespace {

io::InputOptions read_options(const InputOptions& o) {
#ifdef LOOPFIELD_HAVE_OPENVDB
    static const bool vdb_added = (io::add_vdb_input(), true);
    (void)vdb_added;
#endif
    io::InputOptions r = o.read;
    r.fps_given = o.fps_option && o.fps_option->count() > 0;
    return r;
}

void print_report(const std::string& report) {
    if (!report.empty()) std::cerr << report << "\n";
}

#ifdef LOOPFIELD_HAVE_OPENVDB
// --domain: a rule or box parse_vdb_domain() takes.
CLI::Validator vdb_domain_check() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            io::VdbReadOptions parsed;
            try {
                io::parse_vdb_domain(text, parsed);
                return {};
            } catch (const Error& e) {
                return e.what();
            }
        },
        "auto|active|resolution|i0,j0,k0,i1,j1,k1");
}
#endif

}  // namespace

void add_input_options(CLI::App& cmd, InputOptions& o, const std::string& path_name, const std::string& path_help) {
    std::vector<std::string> formats = {"npy", "exr", "vf", "fga"};
#ifdef LOOPFIELD_HAVE_OPENVDB
    formats.push_back("vdb");
#endif
    const std::string frames =
        ".npy (frames, nz, ny, nx, 3) float32; EXR slice atlases, Unity .vf or Unreal .fga as one file, a pattern "
        "(frame.%04d.exr, frame.####.exr) or a directory of numbered files";
    if (path_name.rfind("--", 0) == 0)
        cmd.add_option(path_name, o.path, path_help + " (the options below describe them): " + frames);
    else
        cmd.add_option(path_name, o.path, path_help + ": " + frames)->required();
    cmd.add_option("--input-format", o.read.format, "Input format, if not given by the extension")
        ->check(CLI::IsMember(formats));
    cmd.add_option("--voxel-size", o.read.placement.voxel_size,
                   "Voxel size h in world units (for .npy, .vf and plain EXR atlases)")
        ->check(number_above(0.0))
        ->capture_default_str();
    cmd.add_option_function<std::vector<double>>(
           "--origin", [&o](const std::vector<double>& v) { o.read.placement.origin = {v[0], v[1], v[2]}; },
           "World position of the grid's corner, x,y,z (default 0,0,0)")
        ->delimiter(',')
        ->expected(3)
        ->check(finite_number());
    o.fps_option = cmd.add_option("--fps", o.read.fps,
                                  "Frame rate of the input (EXR files with loopfield attributes carry their own)")
                       ->check(number_above(0.0))
                       ->capture_default_str();
    cmd.add_option("--tiles-x", o.read.exr_tiles_x, "Plain EXR atlas (no loopfield attributes): tiles per atlas row")
        ->check(whole_number_at_least(1));
    cmd.add_option("--slices", o.read.exr_slices, "Plain EXR atlas: number of slices (nz)")
        ->check(whole_number_at_least(1));
#ifdef LOOPFIELD_HAVE_OPENVDB
    cmd.add_option("--grid", o.read.vdb_grid, "VDB: velocity grid name (default: the first of vel, velocity, v)");
    cmd.add_flag("--fill-gaps", o.read.vdb_fill_gaps, "VDB: fill missing frame numbers by linear interpolation");
    cmd.add_option("--domain", o.read.vdb_domain,
                   "VDB: dense domain: auto (file_base_resolution, else active), active (union of active boxes), "
                   "resolution, or an index box i0,j0,k0,i1,j1,k1")
        ->check(vdb_domain_check())
        ->capture_default_str();
    cmd.add_option("--velocity-unit", o.read.vdb_velocity_unit,
                   "VDB: the velocity's unit: auto (Mantaflow's for a Blender fluid cache, else world), world (world "
                   "units per second) or mantaflow (grid cells per Mantaflow time unit, converted)")
        ->check(CLI::IsMember({"auto", "world", "mantaflow"}))
        ->capture_default_str();
    cmd.add_option("--mantaflow-time-scale", o.read.vdb_mantaflow_time_scale,
                   "VDB: the Blender fluid domain's Time Scale, which its cache does not record (Mantaflow units)")
        ->check(number_above(0.0))
        ->capture_default_str();
#endif
}

Sequence load_input(const InputOptions& o) {
    std::string report;
    Sequence s = io::load_input(o.path, read_options(o), &report);
    print_report(report);
    return s;
}

io::OpenedInput open_input(const InputOptions& o) {
    io::OpenedInput in = io::open_input(o.path, read_options(o));
    print_report(in.report);
    return in;
}

}  // namespace loopfield::cli
