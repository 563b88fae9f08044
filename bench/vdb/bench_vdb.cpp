// Load time of OpenVDB velocity caches against reading the same frames from .npy, in the same run.
//
//   bench_vdb [repeats]
//
// 1. The real Blender fire cache (14 staggered half-float files, gap filled) vs one .npy of
//    the dense result.
// 2. A 50 x 50 x 100 sequence written by write_vdb_frame (sparse: a plume in a quiet box)
//    vs the same frames as one .npy.
// Printed: median times, bytes on disk, and the ratios vdb / npy.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <unistd.h>

#include "loopfield/error.hpp"
#include "loopfield/io/npy.hpp"
#include "loopfield/io/vdb.hpp"

namespace fs = std::filesystem;
using namespace loopfield;

namespace {

double median_seconds(int repeats, const std::function<void()>& run) {
    std::vector<double> t;
    for (int r = 0; r < repeats; ++r) {
        const auto start = std::chrono::steady_clock::now();
        run();
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

std::uintmax_t bytes_of(const std::vector<std::string>& files) {
    std::uintmax_t n = 0;
    for (const auto& f : files) n += fs::file_size(f);
    return n;
}

// A rising plume: zero outside a column, swirling inside it, changing with t.
Sequence plume(int frames) {
    Sequence s;
    s.grid.dims = {50, 50, 100};
    s.grid.voxel_size = 0.02;
    s.fps = 30.0;
    for (int t = 0; t < frames; ++t) {
        Frame f(s.grid.voxel_count(), glm::vec3(0.0f));
        for (int z = 0; z < 100; ++z)
            for (int y = 0; y < 50; ++y)
                for (int x = 0; x < 50; ++x) {
                    const float dx = x - 25.0f, dy = y - 25.0f;
                    const float r = std::sqrt(dx * dx + dy * dy) / (6.0f + 0.12f * z);
                    if (r > 1.0f) continue;
                    const float a = 1.0f - r, w = std::sin(0.2f * z - 0.3f * t);
                    f[s.grid.index(x, y, z)] = a * glm::vec3(-dy * 0.05f * w, dx * 0.05f * w, 1.0f + 0.2f * w);
                }
        s.frames.push_back(std::move(f));
    }
    return s;
}

struct Row {
    const char* what;
    double vdb_s, npy_s;
    std::uintmax_t vdb_bytes, npy_bytes;
};

void print(const Row& r, int frames, std::size_t voxels) {
    std::printf("%-34s vdb %8.2f ms  npy %8.2f ms  ratio vdb/npy %6.2f   (%.1f Mvoxel-frames/s vdb)\n", r.what,
                1e3 * r.vdb_s, 1e3 * r.npy_s, r.vdb_s / r.npy_s, frames * double(voxels) / r.vdb_s * 1e-6);
    std::printf("%-34s vdb %8.2f MB  npy %8.2f MB  ratio vdb/npy %6.3f\n", "  bytes on disk", r.vdb_bytes * 1e-6,
                r.npy_bytes * 1e-6, double(r.vdb_bytes) / double(r.npy_bytes));
}

}  // namespace

int main(int argc, char** argv) try {
    const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    const fs::path tmp = fs::temp_directory_path() / ("loopfield_bench_vdb_" + std::to_string(::getpid()));
    fs::create_directories(tmp);
    std::printf("median of %d runs each\n", repeats);

    // 1. Blender fire cache.
    const std::string fire_dir = std::string(LOOPFIELD_SHARED_DATA) + "/vdb/blender-fire";
    if (fs::exists(fire_dir)) {
        io::VdbReadOptions o;
        o.fill_gaps = true;
        const io::VdbSequence fire = io::read_vdb_sequence(fire_dir, o);
        const std::string npy = (tmp / "fire.npy").string();
        io::write_npy(npy, fire.sequence);
        const double vdb_s = median_seconds(repeats, [&] { io::read_vdb_sequence(fire_dir, o); });
        const double npy_s = median_seconds(repeats, [&] { io::read_npy(npy, fire.sequence.grid, fire.sequence.fps); });
        std::printf("blender-fire: %s\n", describe(fire.sequence.grid).c_str());
        std::printf("  (the Blender files also hold density, flame, shadow and temperature: their bytes count too)\n");
        print({"blender-fire load (14 files, 15 fr)", vdb_s, npy_s, bytes_of(fire.report.files), bytes_of({npy})},
              fire.sequence.frame_count(), fire.sequence.grid.voxel_count());
    } else {
        std::printf("blender-fire: not found in %s, skipped\n", fire_dir.c_str());
    }

    // 2. 50 x 50 x 100 written by write_vdb_frame.
    const int frames = 24;
    const Sequence s = plume(frames);
    const std::string npy = (tmp / "plume.npy").string();
    for (const bool half : {false, true}) {
        const fs::path dir = tmp / (half ? "plume_half" : "plume_float");
        fs::create_directories(dir);
        std::vector<std::string> files;
        io::VdbWriteOptions w;
        w.tolerance = 1e-4f;
        w.half_float = half;
        w.fps = s.fps;
        w.loop_length = frames;
        const double vdb_write_s = median_seconds(repeats, [&] {
            files.clear();
            for (int t = 0; t < frames; ++t) {
                char name[32];
                std::snprintf(name, sizeof name, "/p_%04d.vdb", t);
                w.frame_index = t;
                files.push_back(dir.string() + name);
                io::write_vdb_frame(files.back(), s.grid, s.frames[t], w);
            }
        });
        const double npy_write_s = median_seconds(repeats, [&] { io::write_npy(npy, s); });
        const std::string pattern = dir.string() + "/p_%04d.vdb";
        const double vdb_s = median_seconds(repeats, [&] { io::read_vdb_sequence(pattern); });
        const double npy_s = median_seconds(repeats, [&] { io::read_npy(npy, s.grid, s.fps); });
        print({half ? "50x50x100 x24 half load" : "50x50x100 x24 float load", vdb_s, npy_s, bytes_of(files),
               bytes_of({npy})},
              frames, s.grid.voxel_count());
        std::printf("%-34s vdb %8.2f ms  npy %8.2f ms  ratio vdb/npy %6.2f\n", "  write", 1e3 * vdb_write_s,
                    1e3 * npy_write_s, vdb_write_s / npy_write_s);
    }
    fs::remove_all(tmp);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_vdb: %s\n", e.what());
    return 1;
}
