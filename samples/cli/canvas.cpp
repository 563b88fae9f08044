#include "canvas.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>

#include <stb_easy_font.h>
#include <stb_image_write.h>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"

namespace loopfield::cli {

Canvas::Canvas(int w, int h, const Rgb& background) : w_(w), h_(h), pixels_(std::size_t(w) * std::size_t(h) * 3) {
    for (std::size_t i = 0; i < pixels_.size(); i += 3)
        for (std::size_t k = 0; k < 3; ++k) pixels_[i + k] = background[k];
}

void Canvas::blend(int x, int y, const Rgb& c, double alpha) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    unsigned char* p = &pixels_[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3];
    for (int k = 0; k < 3; ++k) p[k] = static_cast<unsigned char>(std::lround(p[k] + alpha * (c[std::size_t(k)] - p[k])));
}

void Canvas::rect(int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int y = std::max(y0, 0); y < std::min(y1, h_); ++y)
        for (int x = std::max(x0, 0); x < std::min(x1, w_); ++x) blend(x, y, c, 1.0);
}

void Canvas::line(double x0, double y0, double x1, double y1, const Rgb& c, double width) {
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

void Canvas::text(double x, double y, const std::string& s, const Rgb& c, double scale) {
    std::vector<float> quads(std::max<std::size_t>(s.size(), 1) * 270 * 4);  // 16 bytes a vertex
    std::string copy = s;
    const int n = stb_easy_font_print(0, 0, copy.data(), nullptr, quads.data(), int(quads.size() * sizeof(float)));
    for (int q = 0; q < n; ++q) {
        const float* v = &quads[std::size_t(q) * 16];  // 4 vertices of (x, y, z, rgba)
        rect(int(std::lround(x + v[0] * scale)), int(std::lround(y + v[1] * scale)), int(std::lround(x + v[8] * scale)),
             int(std::lround(y + v[9] * scale)), c);
    }
}

double Canvas::text_width(const std::string& s, double scale) {
    std::string copy = s;
    return stb_easy_font_width(copy.data()) * scale;
}

void write_png(const std::string& path, const Canvas& c) {
    write_file_atomically(path, [&](std::ostream& out) {
        const int rc = stbi_write_png_to_func(
            [](void* ctx, void* data, int size) { static_cast<std::ostream*>(ctx)->write(static_cast<char*>(data), size); },
            &out, c.width(), c.height(), 3, c.data(), c.width() * 3);
        if (!rc) throw Error(path + ": PNG encoding failed");
    });
}

}  // namespace loopfield::cli
