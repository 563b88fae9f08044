// The flame's picture: emission and absorption along the view axis, a blackbody colour, tone-mapped.
#include <algorithm>
#include <cmath>

#include "loopfield/error.hpp"
#include "loopfield/flame.hpp"

namespace loopfield {
namespace {

// The colour ramp: a blackbody's colour at 1000 K for ambient air (0) to 2400 K, an orange-yellow, at a
// flame's core (1), with a brightness that grows as the cube of the temperature, so that the flame
// fades through orange and red to its tips as it cools (a blackbody's own brightness falls too
// steeply to show a flame's length).
double kelvin(double temperature) { return 1000.0 + 1400.0 * std::max(temperature, 0.0); }

// Planck's law at the three primaries' wavelengths (metres), scaled to luminance 1.
std::array<double, 3> blackbody_colour(double k) {
    static const double lambda[3] = {610e-9, 550e-9, 465e-9};
    const double c2 = 1.4388e-2;  // m K
    std::array<double, 3> b{};
    for (int c = 0; c < 3; ++c) b[std::size_t(c)] = std::pow(lambda[c], -5.0) / std::expm1(c2 / (lambda[c] * k));
    const double luminance = 0.2126 * b[0] + 0.7152 * b[1] + 0.0722 * b[2];
    for (double& v : b) v /= luminance;
    return b;
}

// Light emitted per unit length, before the emitter's scale: the ramp's colour times its brightness.
std::array<double, 3> emitted(double temperature) {
    const double t = std::max(temperature, 0.0);
    std::array<double, 3> c = blackbody_colour(kelvin(t));
    for (double& v : c) v *= t * t * t;
    return c;
}

float to_srgb(double linear) {
    const double l = std::clamp(linear, 0.0, 1.0);
    return float(l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055);
}

// The tone map: light L (in the exposure's units) to linear display 1 - exp(-L); L = 1 shows at 0.8.
const double kWhite = -std::log(0.2);

// The emission table: temperatures 0 to twice the emitter's, in this many entries.
constexpr int kTable = 1024;
constexpr double kTableTop = 2.0;

}  // namespace

double FlameImage::brightness() const {
    const std::size_t n = std::size_t(width) * std::size_t(height);
    if (n == 0) return 0.0;
    double sum = 0.0;
    for (std::size_t p = 0; p < n; ++p) sum += 0.2126 * rgb[3 * p] + 0.7152 * rgb[3 * p + 1] + 0.0722 * rgb[3 * p + 2];
    return sum / double(n);
}

FlameRenderer::FlameRenderer(const Grid& grid, const FlameOptions& options) : grid_(grid), options_(options) {
    grid_.validate();
    options_.validate();
    up_ = options_.axis == 2 ? 1 : 2;
    across_ = options_.axis == 0 ? 1 : 0;
    const int h = grid_.dims[up_];
    scale_ = std::max(1, (options_.min_height + h - 1) / h);
    const std::int64_t width = std::int64_t(grid_.dims[across_]) * scale_, height = std::int64_t(h) * scale_;
    if (width * height > (std::int64_t(1) << 26))
        throw Error("flame: a picture of " + std::to_string(width) + " x " + std::to_string(height) +
                    " pixels is too large; give a smaller min_height");
    width_ = int(width);
    height_ = int(height);
    exposure_ = kWhite * options_.exposure;
    const double diameter = 2.0 * options_.emitter.radius;
    sigma_ = options_.smoke_opacity / diameter;
    const double norm = diameter;  // emitted(1) has luminance 1
    emission_step_ = float(kTableTop * options_.temperature / (kTable - 1));
    emission_.resize(kTable);
    for (int i = 0; i < kTable; ++i) {
        const std::array<double, 3> b = emitted(i * kTableTop / (kTable - 1));
        for (int c = 0; c < 3; ++c) emission_[std::size_t(i)][std::size_t(c)] = float(b[std::size_t(c)] / norm);
    }
}

std::array<float, 3> FlameRenderer::emission(float temperature) const {
    const float u = std::clamp(temperature / emission_step_, 0.0f, float(kTable - 1));
    const int i = std::min(int(u), kTable - 2);
    const float f = u - float(i);
    const std::array<float, 3>& a = emission_[std::size_t(i)];
    const std::array<float, 3>& b = emission_[std::size_t(i) + 1];
    return {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])};
}

std::array<float, 3> FlameRenderer::display_colour(double temperature, double amount) const {
    const std::array<float, 3> e = emission(float(temperature));
    const double diameter = 2.0 * options_.emitter.radius;
    std::array<float, 3> out{};
    for (int c = 0; c < 3; ++c) out[std::size_t(c)] = to_srgb(-std::expm1(-exposure_ * amount * e[std::size_t(c)] * diameter));
    return out;
}

void FlameRenderer::check(const Flame& flame) const {
    if (flame.grid() != grid_)
        throw Error("flame: rendering a flame on " + describe(flame.grid()) + " with a renderer for " + describe(grid_));
    const FlameOptions& o = flame.options();
    if (o.temperature != options_.temperature || o.emitter.radius != options_.emitter.radius)
        throw Error("flame: the flame's temperature and emitter are not those the renderer was made for");
}

void FlameRenderer::render(const Flame& flame, FlameImage& image) const {
    check(flame);
    const std::vector<float>& temperature = flame.temperature();
    const std::vector<float>& smoke = flame.smoke();
    const int axis = options_.axis, w = grid_.dims[across_], h = grid_.dims[up_];
    const float length = float(grid_.voxel_size);
    const float sigma = float(sigma_), ambient = float(options_.ambient);
    // One ray per voxel column, marched front (index 0) to back, through the flame's box only.
    const auto [lo, hi] = flame.active_box();
    std::vector<float> light(std::size_t(w) * std::size_t(h) * 3, 0.0f);
    for (int j = lo[up_]; j < hi[up_]; ++j)
        for (int i = lo[across_]; i < hi[across_]; ++i) {
            glm::ivec3 v(0);
            v[across_] = i;
            v[up_] = j;
            float r = 0.0f, g = 0.0f, b = 0.0f, transmittance = 1.0f;
            for (int k = lo[axis]; k < hi[axis]; ++k) {
                v[axis] = k;
                const std::size_t at = grid_.index(v.x, v.y, v.z);
                const float s = smoke[at], t = temperature[at];
                if (s <= 0.0f && t <= 0.0f) continue;
                // A voxel of constant emission e and absorption a over length d gives e d (1 - exp(-a d)) / (a d).
                const float depth_optical = sigma * s * length;
                const float kept = std::exp(-depth_optical);
                const float path = depth_optical > 1e-4f ? (1.0f - kept) / sigma / s : length;
                const std::array<float, 3> e = emission(t);
                const float scattered = ambient * sigma * s;  // in-scattered ambient light, per unit length
                r += transmittance * (e[0] + scattered) * path;
                g += transmittance * (e[1] + scattered) * path;
                b += transmittance * (e[2] + scattered) * path;
                transmittance *= kept;
            }
            float* out = &light[(std::size_t(h - 1 - j) * std::size_t(w) + std::size_t(i)) * 3];
            const double diameter = 2.0 * options_.emitter.radius;  // the table's unit of light
            out[0] = to_srgb(-std::expm1(-exposure_ * r * diameter));
            out[1] = to_srgb(-std::expm1(-exposure_ * g * diameter));
            out[2] = to_srgb(-std::expm1(-exposure_ * b * diameter));
        }
    // Enlarged bilinearly: pixel centres map back to voxel-image coordinates.
    image.width = width_;
    image.height = height_;
    image.rgb.resize(std::size_t(width_) * std::size_t(height_) * 3);
    const float inv = 1.0f / float(scale_);
    for (int py = 0; py < height_; ++py) {
        const float vy = std::clamp((float(py) + 0.5f) * inv - 0.5f, 0.0f, float(h - 1));
        const int y0 = std::min(int(vy), std::max(h - 2, 0)), y1 = std::min(y0 + 1, h - 1);
        const float fy = vy - float(y0);
        for (int px = 0; px < width_; ++px) {
            const float vx = std::clamp((float(px) + 0.5f) * inv - 0.5f, 0.0f, float(w - 1));
            const int x0 = std::min(int(vx), std::max(w - 2, 0)), x1 = std::min(x0 + 1, w - 1);
            const float fx = vx - float(x0);
            float* out = &image.rgb[(std::size_t(py) * std::size_t(width_) + std::size_t(px)) * 3];
            for (int c = 0; c < 3; ++c) {
                auto at = [&](int x, int y) { return light[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)]; };
                const float top = at(x0, y0) + fx * (at(x1, y0) - at(x0, y0));
                const float bottom = at(x0, y1) + fx * (at(x1, y1) - at(x0, y1));
                out[c] = top + fy * (bottom - top);
            }
        }
    }
}

double FlameRenderer::emission_height(const Flame& flame, double share) const {
    check(flame);
    const std::vector<float>& temperature = flame.temperature();
    std::vector<double> layer(std::size_t(grid_.dims.z), 0.0);
    const auto [lo, hi] = flame.active_box();
    double total = 0.0;
    for (int z = lo.z; z < hi.z; ++z) {
        double sum = 0.0;
        for (int y = lo.y; y < hi.y; ++y)
            for (int x = lo.x; x < hi.x; ++x) {
                const float t = temperature[grid_.index(x, y, z)];
                if (t <= 0.0f) continue;
                const std::array<float, 3> e = emission(t);
                sum += 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2];
            }
        layer[std::size_t(z)] = sum;
        total += sum;
    }
    if (!(total > 0.0)) return 0.0;
    double below = 0.0;
    for (std::size_t z = 0; z < layer.size(); ++z) {
        if (below + layer[z] >= share * total) {
            const double f = layer[z] > 0.0 ? (share * total - below) / layer[z] : 0.0;
            return (double(z) + f) * grid_.voxel_size;
        }
        below += layer[z];
    }
    return double(layer.size()) * grid_.voxel_size;
}

}  // namespace loopfield
