#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"

namespace loopfield::cli {
namespace {

using Rgb = std::array<unsigned char, 3>;

class Canvas {
public:
    Canvas(int w, int h) : w_(w), h_(h), pixels_(std::size_t(w) * std::size_t(h) * 3, 255) {}

    void blend(int x, int y, const Rgb& c, double alpha) {
        if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
        unsigned char* p = &pixels_[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3];
        for (int k = 0; k < 3; ++k) p[k] = static_cast<unsigned char>(std::lround(p[k] + alpha * (c[std::size_t(k)] - p[k])));
    }
    void rect(int x0, int y0, int x1, int y1, const Rgb& c) {
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) blend(x, y, c, 1.0);
    }
    // An anti-aliased line `width` pixels wide: coverage from the distance to the segment.
    void line(double x0, double y0, double x1, double y1, const Rgb& c, double width) {
        const int xa = int(std::floor(std::min(x0, x1) - width)), xb = int(std::ceil(std::max(x0, x1) + width));
        const int ya = int(std::floor(std::min(y0, y1) - width)), yb = int(std::ceil(std::max(y0, y1) + width));
        const double dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
        for (int y = ya; y <= yb; ++y)
            for (int x = xa; x <= xb; ++x) {
                const double t = len2 > 0 ? std::clamp(((x - x0) * dx + (y - y0) * dy) / len2, 0.0, 1.0) : 0.0;
                const double d = std::hypot(x - (x0 + t * dx), y - (y0 + t * dy));
                const double coverage = std::clamp(width / 2 + 0.5 - d, 0.0, 1.0);
                if (coverage > 0) blend(x, y, c, coverage);
            }
    }
    // stb_easy_font emits axis-aligned quads; `scale` enlarges its 7-pixel-high glyphs.
    void text(double x, double y, const std::string& s, const Rgb& c, double scale = 2.0) {
        std::vector<float> quads(std::max<std::size_t>(s.size(), 1) * 270 * 4);  // 16 bytes a vertex
        std::string copy = s;
        const int n = stb_easy_font_print(0, 0, copy.data(), nullptr, quads.data(), int(quads.size() * sizeof(float)));
        for (int q = 0; q < n; ++q) {
            const float* v = &quads[std::size_t(q) * 16];  // 4 vertices of (x, y, z, rgba)
            rect(int(std::lround(x + v[0] * scale)), int(std::lround(y + v[1] * scale)),
                 int(std::lround(x + v[8] * scale)), int(std::lround(y + v[9] * scale)), c);
        }
    }
    static double text_width(const std::string& s, double scale = 2.0) {
        std::string copy = s;
        return stb_easy_font_width(copy.data()) * scale;
    }
    const unsigned char* data() const { return pixels_.data(); }

private:
    int w_, h_;
    std::vector<unsigned char> pixels_;
};

// A "nice" tick step near range / 5: 1, 2 or 5 times a power of ten.
double tick_step(double range) {
    const double raw = range / 5.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    for (double m : {1.0, 2.0, 5.0})
        if (m * p >= raw) return m * p;
    return 10.0 * p;
}

std::string format_tick(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

void write_line_plot(const std::string& path, const std::vector<PlotSeries>& series, const PlotOptions& o) {
    if (series.empty()) throw Error(path + ": nothing to plot");
    if (o.width < 200 || o.height < 150) throw Error(path + ": plot size too small");
    std::size_t points = 0;
    double y_max = 0.0;
    for (const PlotSeries& s : series) {
        points = std::max(points, s.values.size());
        for (double v : s.values) {
            if (!std::isfinite(v)) throw Error(path + ": series '" + s.label + "' has a non-finite value");
            y_max = std::max(y_max, v);
        }
    }
    if (points < 2) throw Error(path + ": series need at least 2 points");
    if (y_max <= 0.0) y_max = 1.0;
    const double step = tick_step(y_max);
    y_max = std::ceil(y_max / step) * step;

    Canvas c(o.width, o.height);
    const Rgb ink{40, 40, 40}, grid{225, 225, 225}, marker{170, 170, 170};
    const double left = 80, right = o.width - 20.0, top = 75, bottom = o.height - 60.0;
    auto px = [&](double x) { return left + (right - left) * x / double(points - 1); };
    auto py = [&](double y) { return bottom - (bottom - top) * y / y_max; };

    for (double y = 0; y <= y_max + 1e-9 * y_max; y += step) {
        c.line(left, py(y), right, py(y), grid, 1.0);
        const std::string label = format_tick(y);
        c.text(left - 10 - Canvas::text_width(label), py(y) - 6, label, ink);
    }
    for (double xm : o.x_markers)
        for (double y = top; y < bottom; y += 12) c.line(px(xm), y, px(xm), std::min(y + 6, bottom), marker, 1.5);
    const double x_step = tick_step(double(points - 1));
    for (double x = 0; x <= double(points - 1); x += x_step) {
        const std::string label = format_tick(x);
        c.text(px(x) - Canvas::text_width(label) / 2, bottom + 10, label, ink);
    }
    c.line(left, bottom, right, bottom, ink, 1.5);
    c.line(left, top, left, bottom, ink, 1.5);

    for (const PlotSeries& s : series)
        for (std::size_t i = 1; i < s.values.size(); ++i)
            c.line(px(double(i - 1)), py(s.values[i - 1]), px(double(i)), py(s.values[i]), s.rgb, 2.0);

    c.text(left, 12, o.title, ink, 2.5);
    c.text((left + right) / 2 - Canvas::text_width(o.x_label) / 2, bottom + 35, o.x_label, ink);
    c.text(10, top - 28, o.y_label, ink);
    // Legend, top right.
    double ly = top + 10;
    for (const PlotSeries& s : series) {
        const double lx = right - 190;
        c.rect(int(lx), int(ly + 3), int(lx + 24), int(ly + 9), s.rgb);
        c.text(lx + 32, ly - 1, s.label, ink);
        ly += 22;
    }

    int rc = 0;
    write_file_atomically(path, [&](std::ostream& out) {
        rc = stbi_write_png_to_func(
            [](void* ctx, void* data, int size) { static_cast<std::ostream*>(ctx)->write(static_cast<char*>(data), size); },
            &out, o.width, o.height, 3, c.data(), o.width * 3);
        if (!rc) throw Error(path + ": PNG encoding failed");
    });
}

}  // namespace loopfield::cli
