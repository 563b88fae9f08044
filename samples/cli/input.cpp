#include "input.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "loopfield/error.hpp"
#include "loopfield/io/engine_formats.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/npy.hpp"

namespace loopfield::cli {
namespace {

const std::vector<std::string> kFormats = {"npy", "exr", "vf", "fga"};

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext.empty() ? ext : ext.substr(1);
}

// One static field per file (.vf, .fga), as frames of one sequence on the first file's grid.
template <class ReadGrid>
Sequence read_static_files(const InputOptions& o, const std::string& ext, ReadGrid&& read) {
    Sequence seq;
    seq.fps = o.fps;
    const std::vector<io::FrameFile> files = io::find_frame_files(o.path, ext);
    for (std::size_t i = 0; i < files.size(); ++i) {
        Grid grid;
        seq.frames.push_back(read(files[i].path, grid));
        if (i == 0)
            seq.grid = grid;
        else if (grid != seq.grid)
            throw Error(files[i].path + ": grid " + describe(grid) + " differs from " + describe(seq.grid) + " of " +
                        files[0].path);
    }
    seq.validate();
    return seq;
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
}

std::string input_format(const InputOptions& o) {
    if (!o.format.empty()) return o.format;
    std::error_code ec;
    if (std::filesystem::is_directory(o.path, ec)) {
        std::set<std::string> found;
        for (const auto& entry : std::filesystem::directory_iterator(o.path, ec)) {
            const std::string ext = lower_extension(entry.path().string());
            if (std::find(kFormats.begin(), kFormats.end(), ext) != kFormats.end() && ext != "npy") found.insert(ext);
        }
        if (found.size() == 1) return *found.begin();
        throw Error(o.path + ": directory holds " + (found.empty() ? "no frame files" : "several kinds of frame files") +
                    "; state --input-format (" + input_formats() + ")");
    }
    return lower_extension(o.path);
}

Sequence load_input(const InputOptions& o) {
    const std::string format = input_format(o);
    if (format == "npy") return io::read_npy(o.path, o.placement, o.fps);
    if (format == "exr") {
        io::ExrReadOptions exr;
        exr.tiles_x = o.tiles_x;
        exr.slices = o.slices;
        exr.placement = o.placement;
        exr.fps = o.fps;
        return io::read_exr_sequence(o.path, exr);
    }
    if (format == "vf")
        return read_static_files(o, "vf", [&](const std::string& file, Grid& grid) {
            io::BoxFrame f = io::read_vf(file);
            grid = o.placement;
            grid.dims = f.dims;
            return std::move(f.frame);
        });
    if (format == "fga")
        return read_static_files(o, "fga", [&](const std::string& file, Grid& grid) {
            io::BoxFrame f = io::read_fga(file);
            grid = io::cubic_grid(f, file);
            return std::move(f.frame);
        });
    throw Error(o.path + ": unknown input format '" + format + "' (supported: " + input_formats() + ")");
}

}  // namespace loopfield::cli
