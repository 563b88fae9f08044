// loopfield CLI — the flame a loop drives, filmed and drawn (written by `preview` and `demo`):
// flame.gif over the recorded periods, a strip of the frames around each loop point, the side-by-side
// comparison of several loops with the input, and the jerk over time.
#pragma once

#include <string>
#include <vector>

#include "loopfield/flame.hpp"
#include "preview.hpp"

namespace loopfield::cli {

/// A flame's recorded frames as pictures, with their measures' series.
struct FlameFilm {
    std::string label;
    bool periodic = true;  // a loop played forever, or an input played once
    int period = 0;        // the loop's K (frames per period)
    int first = 0;         // the time (frames since the start) of the first recorded frame
    double fps = 24.0;
    int width = 0, height = 0;
    std::vector<std::vector<unsigned char>> frames;  // RGB, 3 bytes a pixel, top row first
    FlameRecord record{1};
    FlameOptions options;
    Grid grid;
};

/// The flame `velocity` drives: warmed up for one period, then `periods` periods recorded (a loop)
/// or every frame the input has left (an input played once). Shows progress under `label`.
FlameFilm film_flame(FrameSource& velocity, bool periodic, const FlameOptions& options, int period, int periods,
                     const std::string& label);

/// flame.gif: every recorded frame, labelled with its time in the loop.
PreviewFile write_flame_gif(const std::string& path, const FlameFilm& film);
/// The frames K - 2 ... K + 2 around each loop point in the record, one row per loop point.
PreviewFile write_flame_strip(const std::string& path, const FlameFilm& film);
/// One row per film: a loop's frames around its first loop point after the warm-up's end, an
/// input's five frames in the middle of its record; each frame at most `frame_height` pixels high.
PreviewFile write_flame_comparison(const std::string& path, const std::vector<const FlameFilm*>& films,
                                   int frame_height = 160);
/// The flame's jerk, RMS |I(t+1) - 2 I(t) + I(t-1)| per recorded frame, for each film, over the
/// input's median (the last film if it is not periodic, else each film's own median).
PreviewFile write_flame_jerk_plot(const std::string& path, const std::vector<const FlameFilm*>& films,
                                  const std::vector<Rgb>& colours);

}  // namespace loopfield::cli
