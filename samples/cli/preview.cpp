#include "preview.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <glm/geometric.hpp>

#include "commands.hpp"
#include "gif.hpp"
#include "loopfield/error.hpp"
#include "loopfield/metrics.hpp"
#include "loopfield/sampler.hpp"
#include "plot.hpp"

namespace loopfield::cli {
namespace {

namespace fs = std::filesystem;

// Palette: speed colours first, then greys for ink and backgrounds.
constexpr int kSpeedColours = 224;
constexpr int kGreys = 256 - kSpeedColours;
const Rgb kInk{245, 245, 245}, kShadow{10, 10, 10}, kStrip{24, 24, 28};

// Viridis, from nine of its colours, linearly between them.
Rgb speed_colour(double s) {
    static const double stops[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},  {44, 113, 142}, {33, 144, 141},
                                       {39, 173, 129}, {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
    const double x = std::clamp(std::isfinite(s) ? s : 0.0, 0.0, 1.0) * 8.0;
    const int i = std::min(int(x), 7);
    const double f = x - i;
    Rgb c;
    for (int k = 0; k < 3; ++k) c[std::size_t(k)] = static_cast<unsigned char>(std::lround(stops[i][k] + f * (stops[i + 1][k] - stops[i][k])));
    return c;
}

std::vector<Rgb> preview_palette() {
    std::vector<Rgb> p;
    for (int i = 0; i < kSpeedColours; ++i) p.push_back(speed_colour(double(i) / (kSpeedColours - 1)));
    for (int i = 0; i < kGreys; ++i) {
        const auto g = static_cast<unsigned char>(std::lround(255.0 * i / (kGreys - 1)));
        p.push_back({g, g, g});
    }
    return p;
}

const char* axis_name(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

// The slice: the voxel layer `layer` along `axis`, drawn with `across` to the right and `up` upwards.
struct Slice {
    int axis = 1, layer = 0;
    int across = 0, up = 2;
    int w = 1, h = 1;  // voxels
    int scale = 1;     // pixels per voxel
    int pw() const { return w * scale; }
    int ph() const { return h * scale; }
};

Slice slice_of(const Grid& g, const PreviewOptions& o) {
    if (o.axis < 0 || o.axis > 2) throw UsageError("preview: --axis must be x, y or z");
    Slice s;
    s.axis = o.axis;
    // The vertical is z unless the slice is across z; the horizontal the remaining axis.
    s.up = o.axis == 2 ? 1 : 2;
    s.across = o.axis == 0 ? 1 : 0;
    s.w = g.dims[s.across];
    s.h = g.dims[s.up];
    const int n = g.dims[o.axis];
    if (o.slice < -1) throw UsageError("preview: --slice " + std::to_string(o.slice) + " is not a voxel layer");
    s.layer = o.slice < 0 ? n / 2 : o.slice;
    if (s.layer >= n)
        throw UsageError("preview: --slice " + std::to_string(o.slice) + " is outside the grid: " + axis_name(o.axis) +
                         " has voxel layers 0.." + std::to_string(n - 1));
    s.scale = o.scale > 0 ? o.scale : std::clamp(int(std::lround(256.0 / std::max(s.w, s.h))), 1, 16);
    if (std::int64_t(s.pw()) * s.ph() > (std::int64_t(1) << 26))
        throw UsageError("preview: --scale " + std::to_string(s.scale) + " makes " + std::to_string(s.pw()) + " x " +
                         std::to_string(s.ph()) + " pixel pictures; give a smaller one");
    return s;
}

glm::dvec3 voxel_centre(const Grid& g, const Slice& s, int i, int j) {
    glm::ivec3 v(0);
    v[s.axis] = s.layer;
    v[s.across] = i;
    v[s.up] = j;
    return g.voxel_center(v.x, v.y, v.z);
}

// The slice's velocities at time t, through the Sampler at voxel centres (row j, column i at j * w + i).
void sample_slice(Sampler& sampler, const Grid& g, const Slice& s, double t, std::vector<glm::vec3>& out) {
    out.resize(std::size_t(s.w) * std::size_t(s.h));
    for (int j = 0; j < s.h; ++j)
        for (int i = 0; i < s.w; ++i) out[std::size_t(j) * std::size_t(s.w) + std::size_t(i)] = sampler.sample(t, voxel_centre(g, s, i, j));
}

// Speed as colour, one square per voxel, and the in-plane velocity as white arrows on a lattice
// about 16 pixels apart, as long as that spacing at the top speed.
void draw_slice(Canvas& c, int x0, int y0, const Slice& s, const std::vector<glm::vec3>& v, double top_speed) {
    for (int j = 0; j < s.h; ++j)
        for (int i = 0; i < s.w; ++i) {
            const glm::vec3& u = v[std::size_t(j) * std::size_t(s.w) + std::size_t(i)];
            const int px = x0 + i * s.scale, py = y0 + (s.h - 1 - j) * s.scale;
            c.rect(px, py, px + s.scale, py + s.scale, speed_colour(double(glm::length(u)) / top_speed));
        }
    const int step = std::max(1, int(std::lround(16.0 / s.scale)));
    const double spacing = step * s.scale;
    for (int j = step / 2; j < s.h; j += step)
        for (int i = step / 2; i < s.w; i += step) {
            const glm::vec3& u = v[std::size_t(j) * std::size_t(s.w) + std::size_t(i)];
            const double a = u[s.across], b = u[s.up];
            const double len = 0.9 * spacing * std::hypot(a, b) / top_speed;
            if (!(len >= 1.5)) continue;
            const double cx = x0 + (i + 0.5) * s.scale, cy = y0 + (s.h - 1 - j + 0.5) * s.scale;
            const double dx = a / std::hypot(a, b), dy = -b / std::hypot(a, b);  // image y grows downwards
            const double x1 = cx - 0.5 * len * dx, y1 = cy - 0.5 * len * dy, x2 = cx + 0.5 * len * dx,
                         y2 = cy + 0.5 * len * dy;
            const double head = std::min(0.35 * len, 5.0);
            const double hx = -dx * head, hy = -dy * head;
            const double cs = std::cos(0.45), sn = std::sin(0.45);
            const double l1x = x2 + hx * cs - hy * sn, l1y = y2 + hx * sn + hy * cs;
            const double l2x = x2 + hx * cs + hy * sn, l2y = y2 - hx * sn + hy * cs;
            for (const auto& [width, colour] : {std::pair<double, Rgb>{2.6, kShadow}, {1.1, kInk}}) {
                c.line(x1, y1, x2, y2, colour, width);
                c.line(x2, y2, l1x, l1y, colour, width);
                c.line(x2, y2, l2x, l2y, colour, width);
            }
        }
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

std::string file_in(const std::string& dir, const PreviewOptions& o, const std::string& name) {
    return (fs::path(dir) / (o.prefix + name)).string();
}

// slice.png: `times` panels side by side, a colour bar, a title.
PreviewFile write_slice_png(const std::string& path, const std::shared_ptr<const Field>& field, const Slice& s,
                            const PreviewOptions& o, double top_speed) {
    const Grid& g = field->grid();
    const int K = field->frame_count(), panels = std::clamp(o.times, 1, K);
    const int margin = 10, gap = 10, top = 50, bar = 16;
    const std::string title = std::string("slice ") + axis_name(s.axis) + " = voxel " + std::to_string(s.layer) +
                              ": speed |v| (colour), in-plane velocity (arrows)";
    const int panels_w = panels * s.pw() + (panels - 1) * gap;
    const int width = std::max(margin + panels_w + 16 + bar + 70, margin + int(Canvas::text_width(title, 1.5)) + margin);
    const int height = top + s.ph() + margin + 16;
    Canvas c(width, height);
    const Rgb text{40, 40, 40};
    c.text(margin, 10, title, text, 1.5);
    Sampler sampler(field);
    std::vector<glm::vec3> values;
    for (int p = 0; p < panels; ++p) {
        const int k = int(std::lround(double(p) * K / panels)) % K;
        const int x0 = margin + p * (s.pw() + gap);
        c.text(x0, top - 18, "t = " + std::to_string(k) + " of " + std::to_string(K), text, 1.5);
        sample_slice(sampler, g, s, double(k), values);
        draw_slice(c, x0, top, s, values, top_speed);
    }
    // Colour bar: 0 at the bottom, the loop's top speed at the top.
    const int bx = margin + panels_w + 16;
    for (int y = 0; y < s.ph(); ++y) c.rect(bx, top + y, bx + bar, top + y + 1, speed_colour(1.0 - double(y) / std::max(1, s.ph() - 1)));
    c.text(bx + bar + 4, top, number(top_speed), text, 1.5);
    c.text(bx + bar + 4, top + s.ph() - 10, "0", text, 1.5);
    c.text(margin, top + s.ph() + 6, axis_name(s.across) + std::string(" ->   ") + axis_name(s.up) + " up", text, 1.5);
    write_png(path, c);
    return {path, "the slice at " + std::to_string(panels) + " times", width, height, 1};
}

}  // namespace

void label_strip(Canvas& c, int height, const std::string& label) {
    c.rect(0, 0, c.width(), height, kStrip);
    const double fit = (c.width() - 12) / std::max(1.0, Canvas::text_width(label, 1.0));
    const double scale = std::clamp(fit, 1.0, 1.5);
    c.text(6, (height - 7 * scale) / 2, label, kInk, scale);
}

int gif_delay(double fps) { return std::max(2, int(std::lround(100.0 / fps))); }

namespace {

// loop.gif: the slice at every frame of one loop.
PreviewFile write_loop_gif(const std::string& path, const std::shared_ptr<const Field>& field, const Slice& s,
                           double top_speed) {
    const Grid& g = field->grid();
    const int K = field->frame_count(), strip = 22;
    const int width = std::max(s.pw(), 120), height = s.ph() + strip;
    Quantizer q(preview_palette());
    Sampler sampler(field);
    std::vector<glm::vec3> values;
    Progress progress("loop.gif");
    write_gif(path, width, height, q.palette(), K, gif_delay(field->fps()), [&](int k, std::vector<std::uint8_t>& px) {
        progress.update(k + 1, K);
        Canvas c(width, height, kStrip);
        label_strip(c, strip, "t = " + std::to_string(k) + " / " + std::to_string(K));
        sample_slice(sampler, g, s, double(k), values);
        draw_slice(c, 0, strip, s, values, top_speed);
        q.quantize(c, px);
    });
    return {path, "the slice over one loop (" + std::to_string(K) + " frames, played in a loop)", width, height, K};
}

// Particles seeded where the flow is: voxels drawn with probability proportional to their speed in
// frame 0 (uniformly when it is still), a uniform point inside each.
class Seeder {
public:
    Seeder(const Field& field, std::uint64_t seed, int threads) : grid_(field.grid()), rng_(seed) {
        Frame f(grid_.voxel_count());
        field.decode_frame(0, &f[0].x, threads);
        cdf_.resize(f.size());
        double sum = 0.0;
        for (std::size_t v = 0; v < f.size(); ++v) cdf_[v] = sum += double(glm::length(f[v]));
        if (!(sum > 0.0))
            for (std::size_t v = 0; v < f.size(); ++v) cdf_[v] = double(v + 1);
    }
    glm::dvec3 operator()() {
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const double target = u(rng_) * cdf_.back();
        const std::size_t v = std::min<std::size_t>(std::size_t(std::upper_bound(cdf_.begin(), cdf_.end(), target) - cdf_.begin()),
                                                    cdf_.size() - 1);
        const std::size_t nx = std::size_t(grid_.dims.x), ny = std::size_t(grid_.dims.y);
        const glm::dvec3 index(double(v % nx), double((v / nx) % ny), double(v / (nx * ny)));
        return grid_.origin + (index + glm::dvec3(u(rng_), u(rng_), u(rng_))) * grid_.voxel_size;
    }

private:
    Grid grid_;
    std::mt19937_64 rng_;
    std::vector<double> cdf_;
};

// particles.gif: two loop periods of particles advected with RK2 (midpoint), projected along the axis.
PreviewFile write_particles_gif(const std::string& path, const std::shared_ptr<const Field>& field, const Slice& s,
                                const PreviewOptions& o, double top_speed) {
    const Grid& g = field->grid();
    const int K = field->frame_count(), frames = 2 * K, strip = 22;
    const int width = std::max(s.pw(), 120), height = s.ph() + strip;
    // Enough cache to decode each unit once per frame group wherever the particles are.
    SamplerOptions so;
    so.cache_bytes = std::clamp<std::size_t>(2 * std::size_t(field->frames_per_group()) * g.voxel_count() * 12,
                                             std::size_t(64) << 20, std::size_t(1) << 30);
    Sampler sampler(field, so);
    Seeder seed(*field, o.seed, o.threads);
    std::vector<glm::dvec3> p(std::size_t(o.particles));
    std::vector<double> speed(p.size(), 0.0);
    for (glm::dvec3& x : p) x = seed();
    // Substeps so no particle moves more than half a voxel per step at the top speed.
    const double dt = 1.0 / field->fps();  // seconds per frame
    const int substeps = std::clamp(int(std::ceil(top_speed * dt / (0.5 * g.voxel_size))), 1, 8);
    const double h = 1.0 / substeps;  // frames
    const glm::dvec3 lo = g.bounds_min(), hi = g.bounds_max();
    auto inside = [&](const glm::dvec3& x) { return glm::all(glm::greaterThanEqual(x, lo)) && glm::all(glm::lessThan(x, hi)); };
    Quantizer q(preview_palette());
    const double dot = s.scale >= 3 ? 2.0 : 1.0;
    Progress progress("particles");
    write_gif(path, width, height, q.palette(), frames, gif_delay(field->fps()), [&](int k, std::vector<std::uint8_t>& px) {
        progress.update(k + 1, frames);
        if (k > 0)  // advance from frame k - 1 to k
            for (std::size_t i = 0; i < p.size(); ++i) {
                for (int n = 0; n < substeps; ++n) {
                    const double t = (k - 1) + n * h;
                    const glm::dvec3 v1(sampler.sample(t, p[i]));
                    const glm::dvec3 mid = p[i] + 0.5 * h * dt * v1;
                    const glm::dvec3 v2(sampler.sample(t + 0.5 * h, mid));
                    p[i] += h * dt * v2;
                    speed[i] = glm::length(v2);
                }
                if (!inside(p[i])) {
                    p[i] = seed();
                    speed[i] = double(glm::length(sampler.sample(double(k), p[i])));
                }
            }
        else
            for (std::size_t i = 0; i < p.size(); ++i) speed[i] = double(glm::length(sampler.sample(0.0, p[i])));
        Canvas c(width, height, kStrip);
        label_strip(c, strip, "t = " + std::to_string(k) + " / " + std::to_string(K) + " (loop " +
                                  std::to_string(k / K + 1) + " of 2)");
        c.rect(0, strip, s.pw(), strip + s.ph(), {12, 12, 12});
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double a = (p[i][s.across] - g.origin[s.across]) / g.voxel_size * s.scale;
            const double b = (p[i][s.up] - g.origin[s.up]) / g.voxel_size * s.scale;
            const int x = int(std::floor(a)), y = strip + s.ph() - 1 - int(std::floor(b));
            const Rgb colour = speed_colour(0.25 + 0.75 * speed[i] / top_speed);  // bright enough on black
            c.rect(x, y, x + int(dot), y + int(dot), colour);
        }
        q.quantize(c, px);
    });
    return {path,
            std::to_string(o.particles) + " particles over two loops (" + std::to_string(frames) + " frames, seen along " +
                axis_name(s.axis) + ")",
            width, height, frames};
}

}  // namespace

std::vector<PreviewFile> write_field_previews(const std::shared_ptr<const Field>& field, const std::string& dir,
                                              const PreviewOptions& o) {
    if (!field) throw Error("preview: no field");
    if (o.particles < 0) throw UsageError("preview: --particles is " + std::to_string(o.particles) + ", must be >= 0");
    if (o.times < 1) throw UsageError("preview: --times is " + std::to_string(o.times) + ", must be >= 1");
    const Slice s = slice_of(field->grid(), o);
    const double top_speed = field->max_speed() > 0.0 ? field->max_speed() : 1.0;
    std::vector<PreviewFile> files;
    if (o.slice_png) files.push_back(write_slice_png(file_in(dir, o, "slice.png"), field, s, o, top_speed));
    if (o.loop_gif) files.push_back(write_loop_gif(file_in(dir, o, "loop.gif"), field, s, top_speed));
    if (o.particles > 0) files.push_back(write_particles_gif(file_in(dir, o, "particles.gif"), field, s, o, top_speed));
    return files;
}

PreviewFile write_jump_plot(const std::string& path, const std::vector<JumpSeries>& loops, const JumpSeries* input,
                            int K, double unit, const std::string& unit_label) {
    if (!(unit > 0.0)) unit = 1.0;
    std::vector<PlotSeries> series;
    if (input) {
        PlotSeries in{input->label, {}, input->rgb};
        for (double v : input->steps) in.values.push_back(v / unit);
        in.values.resize(std::min<std::size_t>(in.values.size(), std::size_t(2 * K)));
        if (in.values.size() >= 2) series.push_back(std::move(in));
    }
    for (const JumpSeries& l : loops) {
        PlotSeries s{l.label, {}, l.rgb};
        for (int t = 0; t < 2 * K; ++t) s.values.push_back(l.steps[std::size_t(t % K)] / unit);
        series.push_back(std::move(s));
    }
    PlotOptions po;
    po.title = "Jump between consecutive frames, two loop periods (K = " + std::to_string(K) + ")";
    po.x_label = "output frame t (step t -> t+1)";
    po.y_label = "RMS |out(t+1) - out(t)| / " + unit_label;
    po.x_markers = {double(K - 1), double(2 * K - 1)};
    write_line_plot(path, series, po);
    return {path, "the jump between consecutive frames over two periods", po.width, po.height, 1};
}

}  // namespace loopfield::cli
