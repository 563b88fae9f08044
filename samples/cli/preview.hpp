// loopfield CLI — the pictures an artist looks at instead of numbers, written by `preview` and `demo`:
// the jump plot over two periods, a slice through the field at a few times (PNG), the slice over one
// loop and particles advected through two loops (animated GIFs).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "canvas.hpp"
#include "loopfield/field.hpp"

namespace loopfield::cli {

/// A file written, for the tool to print and tests to check.
struct PreviewFile {
    std::string path;
    std::string what;
    int width = 0, height = 0;
    int frames = 1;  // GIF frames; 1 for a PNG
};

struct PreviewOptions {
    int axis = 1;          // the slice's normal and the particles' projection axis: 0 x, 1 y, 2 z
    int slice = -1;        // the slice's voxel layer along `axis`; -1: the middle one
    int times = 4;         // slice.png: panels at t = 0, K/times, 2K/times, ...
    int particles = 2000;  // particles.gif: particles advected; 0 writes none
    int scale = 0;         // pixels per voxel; 0: the panel's long side about 256 pixels (2 to 16)
    std::uint64_t seed = 1;
    std::string prefix;    // file names: PREFIX + slice.png, loop.gif, particles.gif
    bool slice_png = true;
    bool loop_gif = true;
    int threads = 0;       // decoding threads (0: all cores)
};

/// slice.png (the slice at `times` instants, speed as colour and in-plane velocity as arrows),
/// loop.gif (the slice at every frame of one loop: K frames, played in a loop, so the wrap K-1 -> 0
/// shows as any other step does) and particles.gif (particles seeded where the flow is, advected
/// with RK2 through the Sampler and projected along the axis: 2K frames, two loop periods), in
/// `dir` (which must exist). Throws Error naming the file or option (a slice outside the grid).
std::vector<PreviewFile> write_field_previews(const std::shared_ptr<const Field>& field, const std::string& dir,
                                              const PreviewOptions& options);

/// A frame's label strip across the top `height` pixels of a GIF frame: dark, with white text.
void label_strip(Canvas& canvas, int height, const std::string& label);
/// A GIF frame's delay in hundredths of a second at `fps` (at least 2, as browsers play them).
int gif_delay(double fps);

/// One loop's per-frame jumps, for the jump plot.
struct JumpSeries {
    std::string label;
    std::vector<double> steps;  // the loop's K periodic steps RMS|f(t+1) - f(t)|, or an input's steps
    Rgb rgb;
};

/// The jump plot: each loop's steps over two periods (t mod K), the input's (if given) over its
/// first 2K steps, all divided by `unit` (named in the y label), dashed lines at the wraps.
PreviewFile write_jump_plot(const std::string& path, const std::vector<JumpSeries>& loops, const JumpSeries* input,
                            int K, double unit, const std::string& unit_label);

}  // namespace loopfield::cli
