// EXR slice-atlas write and read speed for one 50 x 50 x 100 frame (the paper's grid), half and
// float pixels, no compression and zip, against a raw binary write / read of the frame's float32
// bytes in the same run. MB/s counts the frame's float32 payload (50*50*100*12 bytes = 3.0 MB)
// for every variant, so the ratios compare like with like.
//
//   build/bench/io/loopfield_io_bench [--dir DIR] [--repeats N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "loopfield/io/exr.hpp"

using namespace loopfield;

namespace {

// A smooth swirling field, like a simulation's velocity (compresses as real data does, not as noise).
Frame smooth_frame(const Grid& g) {
    Frame f(g.voxel_count());
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const double a = 0.13 * x, b = 0.11 * y, c = 0.07 * z;
                f[g.index(x, y, z)] = {float(std::sin(a + c) * std::cos(b)), float(std::cos(a) * std::sin(b + c)),
                                       float(1.5 + 0.5 * std::sin(a + b) * std::cos(c))};
            }
    return f;
}

// Median seconds of `repeats` runs.
double median_seconds(int repeats, const std::function<void()>& run) {
    std::vector<double> t;
    for (int i = 0; i < repeats; ++i) {
        const auto start = std::chrono::steady_clock::now();
        run();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    std::string dir = (std::filesystem::temp_directory_path() / "loopfield_io_bench").string();
    int repeats = 9;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (std::strcmp(argv[i], "--dir") == 0) dir = argv[i + 1];
        if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::max(1, std::atoi(argv[i + 1]));
    }
    std::filesystem::create_directories(dir);
    Grid grid;
    grid.dims = {50, 50, 100};
    grid.voxel_size = 0.02;
    const Frame frame = smooth_frame(grid);
    const double mb = double(frame.size() * sizeof(glm::vec3)) / 1e6;

    // Baseline: the same float32 bytes written (through the same atomic temp-and-rename path) and read back.
    const std::string raw = dir + "/frame.raw";
    const double raw_write = median_seconds(repeats, [&] {
        write_file_atomically(raw, [&](std::ostream& out) {
            out.write(reinterpret_cast<const char*>(frame.data()), std::streamsize(frame.size() * sizeof(glm::vec3)));
        });
    });
    Frame back(frame.size());
    const double raw_read = median_seconds(repeats, [&] {
        std::ifstream in(raw, std::ios::binary);
        in.read(reinterpret_cast<char*>(back.data()), std::streamsize(back.size() * sizeof(glm::vec3)));
        if (!in || back != frame) throw Error("raw read-back differs");
    });
    std::printf("EXR slice atlas, %d x %d x %d frame (%.1f MB float32), median of %d runs, page-cached files in %s\n",
                grid.dims.x, grid.dims.y, grid.dims.z, mb, repeats, dir.c_str());
    std::printf("%-16s %10s %10s %10s %11s %11s\n", "variant", "file MB", "write MB/s", "read MB/s", "write/raw",
                "read/raw");
    std::printf("%-16s %10.2f %10.0f %10.0f %11.2f %11.2f\n", "raw float32", mb, mb / raw_write, mb / raw_read, 1.0, 1.0);

    struct Variant {
        const char* name;
        io::ExrPixelType pixel;
        io::ExrCompression compression;
    };
    const Variant variants[] = {{"float, none", io::ExrPixelType::float32, io::ExrCompression::none},
                                {"float, zip", io::ExrPixelType::float32, io::ExrCompression::zip},
                                {"float, piz", io::ExrPixelType::float32, io::ExrCompression::piz},
                                {"half, none", io::ExrPixelType::half, io::ExrCompression::none},
                                {"half, zip", io::ExrPixelType::half, io::ExrCompression::zip},
                                {"half, piz", io::ExrPixelType::half, io::ExrCompression::piz}};
    for (const Variant& v : variants) {
        const std::string path = dir + "/frame.exr";
        io::ExrWriteOptions opt;
        opt.pixel_type = v.pixel;
        opt.compression = v.compression;
        const double w = median_seconds(repeats, [&] { io::write_exr_frame(path, grid, frame, {24.0}, opt); });
        Frame got;
        const double r = median_seconds(repeats, [&] { got = io::read_exr_frame(path); });
        if (v.pixel == io::ExrPixelType::float32 && got != frame) throw Error("EXR float read-back differs");
        const double file_mb = double(std::filesystem::file_size(path)) / 1e6;
        std::printf("%-16s %10.2f %10.0f %10.0f %11.2f %11.2f\n", v.name, file_mb, mb / w, mb / r, raw_write / w,
                    raw_read / r);
    }
    std::filesystem::remove_all(dir);
    return 0;
}
