// loopfield CLI — an RGB canvas to draw pictures on (anti-aliased lines, stb_easy_font text), and
// PNG output through stb_image_write.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace loopfield::cli {

using Rgb = std::array<unsigned char, 3>;

class Canvas {
public:
    Canvas(int width, int height, const Rgb& background = {255, 255, 255});

    int width() const { return w_; }
    int height() const { return h_; }
    /// Mixes `c` into pixel (x, y) by alpha in [0, 1]; pixels off the canvas are ignored.
    void blend(int x, int y, const Rgb& c, double alpha);
    void set(int x, int y, const Rgb& c) { blend(x, y, c, 1.0); }
    /// Fills [x0, x1) x [y0, y1).
    void rect(int x0, int y0, int x1, int y1, const Rgb& c);
    /// An anti-aliased line `width` pixels wide: coverage from the distance to the segment.
    void line(double x0, double y0, double x1, double y1, const Rgb& c, double width);
    /// stb_easy_font text with its top left at (x, y); `scale` enlarges its 7-pixel-high glyphs.
    void text(double x, double y, const std::string& s, const Rgb& c, double scale = 2.0);
    static double text_width(const std::string& s, double scale = 2.0);
    /// Row-major RGB, 3 bytes a pixel, top row first.
    const unsigned char* data() const { return pixels_.data(); }
    const unsigned char* pixel(int x, int y) const { return &pixels_[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3]; }

private:
    int w_, h_;
    std::vector<unsigned char> pixels_;
};

/// Writes the canvas as an RGB PNG through a temporary file. Throws Error naming the file on failure.
void write_png(const std::string& path, const Canvas& canvas);

}  // namespace loopfield::cli
