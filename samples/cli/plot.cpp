#include "plot.hpp"

#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "loopfield/error.hpp"

namespace loopfield::cli {
namespace {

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

    write_png(path, c);
}

}  // namespace loopfield::cli
