// loopfield CLI — a line chart written as PNG (stb_image_write; labels by stb_easy_font).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace loopfield::cli {

struct PlotSeries {
    std::string label;
    std::vector<double> values;     // y at x = 0, 1, 2, ...
    std::array<unsigned char, 3> rgb;
};

struct PlotOptions {
    std::string title;
    std::string x_label;
    std::string y_label;
    std::vector<double> x_markers;  // dashed vertical lines (e.g. loop boundaries)
    int width = 1100;
    int height = 560;
};

/// Draws the series on shared axes (y from 0 to the largest value) and writes a PNG
/// through a temporary file. Throws Error naming the file on failure.
void write_line_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& options);

}  // namespace loopfield::cli
