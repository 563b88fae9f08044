#include "flame_pictures.hpp"

#include <algorithm>
#include <cmath>

#include "commands.hpp"
#include "gif.hpp"
#include "loopfield/error.hpp"
#include "plot.hpp"

namespace loopfield::cli {
namespace {

const Rgb kInk{245, 245, 245}, kDim{150, 150, 160}, kBackground{16, 16, 20};

// The GIF palette: the renderer's blackbody ramp (12 temperatures by 18 amounts of light, from a
// glow to white) and 40 greys for smoke and the background.
std::vector<Rgb> flame_palette(const FlameFilm& film) {
    const FlameRenderer renderer(film.grid, film.options);
    std::vector<Rgb> p;
    auto byte = [](float v) { return static_cast<unsigned char>(std::lround(255.0 * std::clamp(v, 0.0f, 1.0f))); };
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 18; ++j) {
            const double temperature = (0.35 + 1.1 * i / 11.0) * film.options.temperature;
            const double amount = 0.01 * std::pow(2.0, j * 10.0 / 17.0);
            const std::array<float, 3> c = renderer.display_colour(temperature, amount);
            p.push_back({byte(c[0]), byte(c[1]), byte(c[2])});
        }
    for (int i = 0; i < 40; ++i) {
        const auto g = static_cast<unsigned char>(std::lround(std::pow(i / 39.0, 1.6) * 255.0));
        p.push_back({g, g, g});
    }
    return p;
}

// Time t of the run as the loop's frame and period: "t = 58 / 60, loop 2 of 3".
std::string loop_time(const FlameFilm& film, int index) {
    const int t = film.first + index;
    if (!film.periodic) return "input frame " + std::to_string(t);
    const int K = film.period, periods = (int(film.frames.size()) + K - 1) / K;
    return "t = " + std::to_string(t % K) + " / " + std::to_string(K) + ", loop " + std::to_string((t - film.first) / K + 1) +
           " of " + std::to_string(periods);
}

// Draws recorded frame `index`, shrunk by `shrink` (box filter), with its top left at (x0, y0).
void draw_frame(Canvas& c, int x0, int y0, const FlameFilm& film, std::size_t index, int shrink) {
    const std::vector<unsigned char>& f = film.frames[index];
    const int w = film.width / shrink, h = film.height / shrink;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int sum[3] = {0, 0, 0};
            for (int dy = 0; dy < shrink; ++dy)
                for (int dx = 0; dx < shrink; ++dx) {
                    const unsigned char* p = &f[(std::size_t(y * shrink + dy) * std::size_t(film.width) + std::size_t(x * shrink + dx)) * 3];
                    for (int k = 0; k < 3; ++k) sum[k] += p[k];
                }
            const int n = shrink * shrink;
            c.set(x0 + x, y0 + y, {static_cast<unsigned char>(sum[0] / n), static_cast<unsigned char>(sum[1] / n),
                                   static_cast<unsigned char>(sum[2] / n)});
        }
}

// Recorded frames around the loop point at time `point` (K - 2 ... K + 2 in loop time), those in the record.
std::vector<std::size_t> around(const FlameFilm& film, int point) {
    std::vector<std::size_t> out;
    for (int t = point - 2; t <= point + 2; ++t)
        if (t >= film.first && t - film.first < int(film.frames.size())) out.push_back(std::size_t(t - film.first));
    return out;
}

// The frames a comparison row shows: a loop's around its first loop point after the warm-up, an input's mid-record.
std::vector<std::size_t> row_frames(const FlameFilm& film) {
    if (film.periodic) {
        const int point = (film.first / film.period + 1) * film.period;
        return around(film, point);
    }
    const int middle = film.first + int(film.frames.size()) / 2;
    return around(film, middle);
}

void check_film(const FlameFilm& film, const std::string& path) {
    if (film.frames.empty()) throw Error(path + ": the flame '" + film.label + "' recorded no frame");
}

}  // namespace

FlameFilm film_flame(FrameSource& velocity, bool periodic, const FlameOptions& options, int period, int periods,
                     const std::string& label) {
    if (period < 2) throw Error("flame: the period is " + std::to_string(period) + " frames, must be at least 2");
    if (periods < 1) throw Error("flame: " + std::to_string(periods) + " periods recorded, must be at least 1");
    FlameFilm film;
    film.label = label;
    film.periodic = periodic;
    film.period = period;
    film.fps = velocity.fps();
    film.options = options;
    film.grid = velocity.grid();
    FlameRun run;
    run.warmup = period;
    run.frames = periodic ? periods * period : velocity.frame_count() - period;
    if (!periodic && run.frames < 3)
        throw Error("flame: the input has " + std::to_string(velocity.frame_count()) + " frames; the input-driven flame " +
                    "warms up for one period (" + std::to_string(period) + ") and needs 3 more to measure");
    film.first = run.warmup;
    Progress progress("flame " + label);
    film.record = record_flame(
        velocity, periodic, options, run, period,
        [&](int, const FlameImage& image) {
            film.width = image.width;
            film.height = image.height;
            std::vector<unsigned char>& f = film.frames.emplace_back(image.rgb.size());
            for (std::size_t i = 0; i < f.size(); ++i)
                f[i] = static_cast<unsigned char>(std::lround(255.0f * std::clamp(image.rgb[i], 0.0f, 1.0f)));
        },
        [&](int done, int total) { progress.update(done, total); });
    return film;
}

PreviewFile write_flame_gif(const std::string& path, const FlameFilm& film) {
    check_film(film, path);
    const int strip = 22, width = std::max(film.width, 160), height = film.height + strip;
    Quantizer q(flame_palette(film));
    const int frames = int(film.frames.size());
    write_gif(path, width, height, q.palette(), frames, gif_delay(film.fps), [&](int k, std::vector<std::uint8_t>& px) {
        Canvas c(width, height, kBackground);
        label_strip(c, strip, loop_time(film, k));
        draw_frame(c, (width - film.width) / 2, strip, film, std::size_t(k), 1);
        q.quantize(c, px);
    });
    return {path, "the flame " + film.label + " drives (" + std::to_string(frames) + " frames)", width, height, frames};
}

PreviewFile write_flame_strip(const std::string& path, const FlameFilm& film) {
    check_film(film, path);
    std::vector<std::vector<std::size_t>> rows;
    if (film.periodic)
        for (int point = (film.first / film.period + 1) * film.period; point < film.first + int(film.frames.size());
             point += film.period) {
            std::vector<std::size_t> r = around(film, point);
            if (r.size() == 5) rows.push_back(std::move(r));
        }
    if (rows.empty()) rows.push_back(row_frames(film));
    const int gap = 6, margin = 10, title = 30, caption = 18;
    const int width = margin * 2 + 5 * film.width + 4 * gap;
    const int height = title + int(rows.size()) * (caption + film.height + gap) + margin;
    Canvas c(width, height, kBackground);
    c.text(margin, 9, film.periodic ? "the flame " + film.label + " drives, frames K-2 ... K+2 around each loop point"
                                    : "the flame the input drives, five frames mid-record", kInk, 1.5);
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const int y = title + int(r) * (caption + film.height + gap);
        for (std::size_t i = 0; i < rows[r].size(); ++i) {
            const int x = margin + int(i) * (film.width + gap);
            const int t = film.first + int(rows[r][i]);
            const std::string label = film.periodic ? "t = " + std::to_string(t % film.period) + (t % film.period == 0 ? " (wrap)" : "")
                                                    : "frame " + std::to_string(t);
            c.text(x, y + 3, label, t % film.period == 0 && film.periodic ? kInk : kDim, 1.2);
            draw_frame(c, x, y + caption, film, rows[r][i], 1);
        }
    }
    write_png(path, c);
    return {path, "the flame's frames around each loop point", width, height, 1};
}

PreviewFile write_flame_comparison(const std::string& path, const std::vector<const FlameFilm*>& films, int frame_height) {
    if (films.empty()) throw Error(path + ": no flame to compare");
    for (const FlameFilm* f : films) check_film(*f, path);
    const FlameFilm& first = *films.front();
    const int shrink = std::max(1, (first.height + frame_height - 1) / frame_height);
    const int fw = first.width / shrink, fh = first.height / shrink;
    const int gap = 4, margin = 10, label_w = 96, title = 44, caption = 16;
    const std::string heading = "The flame each loop drives: frames K-2 ... K+2 around the loop point";
    const int width = std::max(margin + label_w + 5 * fw + 4 * gap + margin, 2 * margin + int(Canvas::text_width(heading, 1.5)));
    const int height = title + int(films.size()) * (caption + fh + gap) + margin;
    Canvas c(width, height, kBackground);
    c.text(margin, 8, heading, kInk, 1.5);
    c.text(margin, 24, "(the input: five frames of the flame it drives, not looped)", kDim, 1.2);
    for (std::size_t r = 0; r < films.size(); ++r) {
        const FlameFilm& film = *films[r];
        if (film.width != first.width || film.height != first.height)
            throw Error(path + ": the flames '" + film.label + "' and '" + first.label + "' have pictures of different sizes");
        const int y = title + int(r) * (caption + fh + gap);
        c.text(margin, y + caption + fh / 2 - 6, film.label, kInk, 1.5);
        const std::vector<std::size_t> frames = row_frames(film);
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const int x = margin + label_w + int(i) * (fw + gap);
            const int t = film.first + int(frames[i]);
            const bool wrap = film.periodic && t % film.period == 0;
            c.text(x, y + 2, film.periodic ? "t = " + std::to_string(t % film.period) : "frame " + std::to_string(t),
                   wrap ? kInk : kDim, 1.1);
            draw_frame(c, x, y + caption, film, frames[i], shrink);
        }
    }
    write_png(path, c);
    return {path, "the flames of " + std::to_string(films.size()) + " loops side by side around the loop point", width, height, 1};
}

PreviewFile write_flame_jerk_plot(const std::string& path, const std::vector<const FlameFilm*>& films,
                                  const std::vector<Rgb>& colours) {
    if (films.empty()) throw Error(path + ": no flame to plot");
    const FlameFilm* input = films.back()->periodic ? nullptr : films.back();
    const double unit = input ? input->record.jerk_median() : 0.0;
    std::vector<PlotSeries> series;
    int K = 0;
    for (std::size_t i = 0; i < films.size(); ++i) {
        const FlameFilm& f = *films[i];
        const double u = unit > 0.0 ? unit : f.record.jerk_median();
        PlotSeries s{f.label, {}, colours[i % colours.size()]};
        for (double j : f.record.jerk()) s.values.push_back(j / (u > 0.0 ? u : 1.0));
        series.push_back(std::move(s));
        if (f.periodic) K = f.period;
    }
    PlotOptions po;
    po.title = "Flame jerk: RMS |I(t+1) - 2 I(t) + I(t-1)| of the rendered frames";
    po.x_label = "recorded frame t - 1 (after one period of warm-up; the second difference is centred on t)";
    po.y_label = input ? "over the input-driven flame's median" : "over the flame's median";
    for (int t = K; K > 0 && t < int(films.front()->frames.size()); t += K) po.x_markers.push_back(double(t - 1));
    write_line_plot(path, series, po);
    return {path, "the flame's jerk per frame", po.width, po.height, 1};
}

}  // namespace loopfield::cli
