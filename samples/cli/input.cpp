#include "input.hpp"

#include <algorithm>
#include <filesystem>

#include "loopfield/error.hpp"
#include "loopfield/io/npy.hpp"

namespace loopfield::cli {
namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext.empty() ? ext : ext.substr(1);
}

}  // namespace

void add_input_options(CLI::App& cmd, InputOptions& o) {
    cmd.add_option("INPUT", o.path, "Input frames (.npy of shape (frames, nz, ny, nx, 3) float32)")->required();
    cmd.add_option("--input-format", o.format, "Input format, if not given by the extension")
        ->check(CLI::IsMember({"npy"}));
    cmd.add_option("--voxel-size", o.placement.voxel_size, "Voxel size h in world units")->capture_default_str();
    cmd.add_option_function<std::vector<double>>(
           "--origin", [&o](const std::vector<double>& v) { o.placement.origin = {v[0], v[1], v[2]}; },
           "World position of the grid's corner, x,y,z (default 0,0,0)")
        ->delimiter(',')
        ->expected(3);
    cmd.add_option("--fps", o.fps, "Frame rate of the input")->capture_default_str();
}

Sequence load_input(const InputOptions& o) {
    const std::string format = o.format.empty() ? lower_extension(o.path) : o.format;
    if (format == "npy") return io::read_npy(o.path, o.placement, o.fps);
    throw Error(o.path + ": unknown input format '" + format + "' (supported: npy)");
}

}  // namespace loopfield::cli
