#include "input.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "loopfield/error.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/file_source.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/npy.hpp"
#ifdef LOOPFIELD_HAVE_OPENVDB  // OpenVDB caches (io/vdb)
#include <iostream>

#include "loopfield/io/vdb.hpp"
#endif

namespace loopfield::cli {
namespace {

const std::vector<std::string> kFormats = {"npy", "exr", "vf", "fga",
#ifdef LOOPFIELD_HAVE_OPENVDB  // [vdb]
                                           "vdb",
#endif
};

// EXR, .vf and .fga: one file per frame, read on demand. Null for the other formats.
std::unique_ptr<io::FileFrameSource> open_file_sequence(const InputOptions& o, const std::string& format) {
    if (format == "exr") {
        io::ExrReadOptions exr;
        exr.tiles_x = o.tiles_x;
        exr.slices = o.slices;
        exr.placement = o.placement;
        exr.fps = o.fps;
        return io::open_exr_sequence(o.path, exr);
    }
    if (format == "vf") return io::open_vf_sequence(o.path, o.placement, o.fps);
    if (format == "fga") return io::open_fga_sequence(o.path, o.fps);
    return nullptr;
}

}  // namespace

std::string input_formats() {
    std::string s;
    for (const std::string& f : kFormats) s += (s.empty() ? "" : ", ") + f;
    return s;
}

void add_input_options(CLI::App& cmd, InputOptions& o) {
    cmd.add_option("INPUT", o.path,
                   "Input frames: .npy (frames, nz, ny, nx, 3) float32; EXR slice atlases, Unity .vf or Unreal .fga "
                   "as one file, a pattern (frame.%04d.exr, frame.####.exr) or a directory of numbered files")
        ->required();
    cmd.add_option("--input-format", o.format, "Input format, if not given by the extension")
        ->check(CLI::IsMember(kFormats));
    cmd.add_option("--voxel-size", o.placement.voxel_size,
                   "Voxel size h in world units (for .npy, .vf and plain EXR atlases)")
        ->capture_default_str();
    cmd.add_option_function<std::vector<double>>(
           "--origin", [&o](const std::vector<double>& v) { o.placement.origin = {v[0], v[1], v[2]}; },
           "World position of the grid's corner, x,y,z (default 0,0,0)")
        ->delimiter(',')
        ->expected(3);
    cmd.add_option("--fps", o.fps, "Frame rate of the input (EXR files with loopfield attributes carry their own)")
        ->capture_default_str();
    cmd.add_option("--tiles-x", o.tiles_x, "Plain EXR atlas (no loopfield attributes): tiles per atlas row")
        ->check(CLI::PositiveNumber);
    cmd.add_option("--slices", o.slices, "Plain EXR atlas: number of slices (nz)")->check(CLI::PositiveNumber);
#ifdef LOOPFIELD_HAVE_OPENVDB  // OpenVDB caches (io/vdb)
    cmd.add_option("--grid", o.vdb_grid, "VDB: velocity grid name (default: the first of vel, velocity, v)");
    cmd.add_flag("--fill-gaps", o.vdb_fill_gaps, "VDB: fill missing frame numbers by linear interpolation");
    cmd.add_option("--domain", o.vdb_domain,
                   "VDB: dense domain: auto (file_base_resolution, else active), active (union of active boxes), "
                   "resolution, or an index box i0,j0,k0,i1,j1,k1")
        ->capture_default_str();
    o.fps_option = cmd.get_option("--fps");
#endif
}

std::string input_format(const InputOptions& o) {
    if (!o.format.empty()) return o.format;
    std::error_code ec;
    if (std::filesystem::is_directory(o.path, ec)) {
        std::set<std::string> found;
        for (const auto& entry : std::filesystem::directory_iterator(o.path, ec)) {
            const std::string ext = io::lower_extension(entry.path().string());
            if (std::find(kFormats.begin(), kFormats.end(), ext) != kFormats.end() && ext != "npy") found.insert(ext);
        }
        if (found.size() == 1) return *found.begin();
        throw Error(o.path + ": directory holds " + (found.empty() ? "no frame files" : "several kinds of frame files") +
                    "; state --input-format (" + input_formats() + ")");
    }
    return io::lower_extension(o.path);
}

Sequence load_input(const InputOptions& o) {
    const std::string format = input_format(o);
    if (format == "npy") return io::read_npy(o.path, o.placement, o.fps);
    if (auto files = open_file_sequence(o, format)) return io::read_all(*files);
#ifdef LOOPFIELD_HAVE_OPENVDB  // [vdb] the chosen domain and any filled gap go to stderr
    if (format == "vdb") {
        io::VdbReadOptions vdb;
        vdb.grid = o.vdb_grid;
        vdb.fill_gaps = o.vdb_fill_gaps;
        io::parse_vdb_domain(o.vdb_domain, vdb);
        if (o.fps_option && o.fps_option->count() > 0) vdb.fps = o.fps;
        io::VdbSequence read = io::read_vdb_sequence(o.path, vdb);
        std::cerr << read.report.describe() << "\nvdb: " << describe(read.sequence.grid) << "\n";
        return std::move(read.sequence);
    }
#endif
    throw Error(o.path + ": unknown input format '" + format + "' (supported: " + input_formats() + ")");
}

std::unique_ptr<FrameSource> open_input(const InputOptions& o) {
    if (auto files = open_file_sequence(o, input_format(o))) return files;
    return std::make_unique<SequenceSource>(load_input(o));  // read whole, owned by its source
}

}  // namespace loopfield::cli
