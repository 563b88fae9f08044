// A family of statistically stationary velocity fields, each unlike the others, on which the loop's
// defaults are checked and benchmarked: the worst figure over the family is what a default is
// judged by (docs/loops.md). Every field is made on demand, frame by frame, from its seed.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"
#include "loopfield/flowline.hpp"
#include "loopfield/grid.hpp"
#include "synthetic_fields.hpp"

namespace loopfield::stationary {

using synthetic::two_pi;

/// Random standing modes of a closed box: every voxel-centre velocity is a sum of
///   (A_x sin(k_x x) cos(k_y y) cos(k_z z), A_y cos(k_x x) sin(k_y y) cos(k_z z), A_z cos(k_x x) cos(k_y y) sin(k_z z))
/// with k = pi (l, m, n) / N for whole l, m, n >= 1 and A(t) turning in the plane perpendicular to
/// k: divergence-free, and the normal velocity is zero on all six walls (x = 0 and x = N, ...).
class ClosedBox final : public FrameSource {
public:
    ClosedBox(const Grid& grid, int frames, int modes = 48, std::uint32_t seed = 5) : grid_(grid), frames_(frames) {
        grid_.validate();
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        std::uniform_int_distribution<int> whole(1, 6);
        const glm::dvec3 n(grid_.dims);
        double mean_square = 0.0;  // of the speed, over the box
        for (int m = 0; m < modes; ++m) {
            Mode md;
            md.k = glm::dvec3(whole(rng), whole(rng), whole(rng)) * (two_pi / 2.0) / n;
            const glm::dvec3 normal = glm::normalize(md.k);
            // Two perpendicular amplitudes in the plane normal to k, scaled for E(k) ~ k^-5/3.
            glm::dvec3 a(uni(rng) - 0.5, uni(rng) - 0.5, uni(rng) - 0.5);
            a = glm::normalize(a - glm::dot(a, normal) * normal);
            const double size = std::pow(glm::length(md.k) / glm::length(glm::dvec3(two_pi / 2.0) / n), -5.0 / 6.0);
            md.a = a * size;
            md.b = glm::cross(normal, a) * size;
            md.omega = two_pi * (0.01 + 0.03 * uni(rng));
            md.phase = two_pi * uni(rng);
            mean_square += 0.125 * glm::dot(md.a, md.a);  // |A(t)| = |a|; sin^2 cos^2 cos^2 averages 1/8
            modes_.push_back(md);
        }
        for (Mode& md : modes_) {  // unit RMS speed
            md.a /= std::sqrt(mean_square);
            md.b /= std::sqrt(mean_square);
        }
    }

    const Grid& grid() const override { return grid_; }
    double fps() const override { return 24.0; }
    int frame_count() const override { return frames_; }

    std::shared_ptr<const Frame> load(int index) override {
        if (index < 0 || index >= frames_) throw Error("closed box: frame " + std::to_string(index) + " out of range");
        const glm::ivec3 n = grid_.dims;
        auto frame = std::make_shared<Frame>(grid_.voxel_count(), glm::vec3(0.0f));
        std::vector<double> sx(std::size_t(n.x)), cx(sx.size()), sy(std::size_t(n.y)), cy(sy.size()),
            sz(std::size_t(n.z)), cz(sz.size());
        auto table = [](std::vector<double>& s, std::vector<double>& c, double k) {
            for (std::size_t i = 0; i < s.size(); ++i) {
                s[i] = std::sin(k * (double(i) + 0.5));
                c[i] = std::cos(k * (double(i) + 0.5));
            }
        };
        for (const Mode& md : modes_) {
            const double angle = md.omega * double(index) + md.phase;
            const glm::vec3 amp(md.a * std::cos(angle) + md.b * std::sin(angle));
            table(sx, cx, md.k.x);
            table(sy, cy, md.k.y);
            table(sz, cz, md.k.z);
            for (int z = 0; z < n.z; ++z)
                for (int y = 0; y < n.y; ++y) {
                    glm::vec3* row = frame->data() + grid_.index(0, y, z);
                    const double ccy = cy[std::size_t(y)] * cz[std::size_t(z)], scy = sy[std::size_t(y)] * cz[std::size_t(z)],
                                 csz = cy[std::size_t(y)] * sz[std::size_t(z)];
                    for (int x = 0; x < n.x; ++x)
                        row[x] += glm::vec3(float(sx[std::size_t(x)] * ccy), float(cx[std::size_t(x)] * scy),
                                            float(cx[std::size_t(x)] * csz)) *
                                  amp;
                }
        }
        return frame;
    }

private:
    struct Mode {
        glm::dvec3 k, a, b;
        double omega, phase;
    };
    Grid grid_;
    int frames_;
    std::vector<Mode> modes_;
};

/// A Lamb-Oseen vortex tube along z whose centre circles the grid's axis, twisting with height,
/// with a circulation that breathes, over weak turbulence. The vortex moves only in x and y and
/// depends on z only through its centre, so it is divergence-free.
class RotatingVortex final : public FrameSource {
public:
    RotatingVortex(const Grid& grid, int frames)
        : grid_(grid),
          frames_(frames),
          turbulence_(grid, frames, [] {
              synthetic::TurbulenceParams p;
              p.intensity = 0.25;
              p.wind = {0.0, 0.0, 0.0};
              p.seed = 23;
              return p;
          }()) {}

    const Grid& grid() const override { return grid_; }
    double fps() const override { return 24.0; }
    int frame_count() const override { return frames_; }

    std::shared_ptr<const Frame> load(int index) override {
        if (index < 0 || index >= frames_) throw Error("rotating vortex: frame " + std::to_string(index) + " out of range");
        auto frame = std::make_shared<Frame>(*turbulence_.load(index));
        const glm::ivec3 n = grid_.dims;
        const double side = double(std::min(n.x, n.y));
        const double core = 0.12 * side, orbit = 0.15 * side, t = double(index);
        // Peak swirl speed 1.5 (at r = 1.12 core), breathing by a quarter.
        const double circulation = 1.5 * two_pi * core / 0.638 * (1.0 + 0.25 * std::sin(two_pi * t / 53.0));
        for (int z = 0; z < n.z; ++z) {
            const double angle = two_pi * (t / 37.0 + 0.5 * double(z) / double(n.z));
            const double cx = 0.5 * n.x + orbit * std::cos(angle), cy = 0.5 * n.y + orbit * std::sin(angle);
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    const double dx = x + 0.5 - cx, dy = y + 0.5 - cy, r2 = dx * dx + dy * dy + 1e-12;
                    const double swirl = circulation / (two_pi * r2) * (1.0 - std::exp(-r2 / (core * core)));
                    (*frame)[grid_.index(x, y, z)] += glm::vec3(float(-swirl * dy), float(swirl * dx), 0.0f);
                }
        }
        return frame;
    }

private:
    Grid grid_;
    int frames_;
    synthetic::StationaryTurbulence turbulence_;
};

/// One member of the family: a name, what it is, how to make it on a grid, and the flow line a
/// bake follows through it (world coordinates).
struct Field {
    std::string name;
    std::string what;
    std::function<std::unique_ptr<FrameSource>(const Grid&, int frames)> make;
    std::function<FlowLine(const Grid&)> flowline;
};

/// Up the grid's centre along `axis`, from half a voxel inside one face to half a voxel inside the other.
inline FlowLine centre_line(const Grid& g, int axis) {
    const glm::dvec3 lo = g.bounds_min(), hi = g.bounds_max(), c = 0.5 * (lo + hi);
    glm::dvec3 a = c, b = c;
    a[axis] = lo[axis] + 0.5 * g.voxel_size;
    b[axis] = hi[axis] - 0.5 * g.voxel_size;
    FlowLine line;
    line.points = {a, b};
    return line;
}

/// Makes the StationaryTurbulence of `params` on a grid.
inline std::function<std::unique_ptr<FrameSource>(const Grid&, int)> turbulence(const synthetic::TurbulenceParams& params) {
    return [params](const Grid& g, int frames) { return std::make_unique<synthetic::StationaryTurbulence>(g, frames, params); };
}

/// The analytic members. The demo plume's quasi-stationary part joins them where the plume
/// simulator is linked (plume_field.hpp: tests/loops, bench/loops).
inline std::vector<Field> family() {
    using P = synthetic::TurbulenceParams;
    P smooth;
    smooth.wavelength_min = 12.0;
    smooth.wavelength_max = 100.0;
    smooth.energy_slope = -3.0;
    smooth.time_scale = 4.0;  // else its largest eddies barely change over a loop
    smooth.seed = 12;
    P rough;
    rough.wavelength_min = 2.5;
    rough.wavelength_max = 20.0;
    rough.energy_slope = -1.0;
    rough.time_scale = 0.5;
    rough.seed = 13;
    P anisotropic;
    anisotropic.stretch = {1.0, 1.0, 4.0};
    anisotropic.seed = 14;
    P tunnel;
    tunnel.wind = {1.0, 0.0, 0.0};
    tunnel.intensity = 0.3;
    tunnel.seed = 15;

    const auto along_z = [](const Grid& g) { return centre_line(g, 2); };
    return {
        {"kolmogorov", "k^-5/3 over wavelengths 4-50 voxels, a light wind up z", turbulence(P{}), along_z},
        {"smooth", "k^-3 over wavelengths 12-100 voxels: large, smooth eddies, turning 4 times faster", turbulence(smooth),
         along_z},
        {"rough", "k^-1 over wavelengths 2.5-20 voxels: most energy at the voxel scale", turbulence(rough), along_z},
        {"anisotropic", "k^-5/3, structures 4 times longer along z than across", turbulence(anisotropic), along_z},
        {"wind tunnel", "a mean flow of 1 voxel a frame in through -x and out through +x, 30 % turbulence",
         turbulence(tunnel), [](const Grid& g) { return centre_line(g, 0); }},
        {"closed box", "standing modes with no flow through any wall",
         [](const Grid& g, int f) { return std::make_unique<ClosedBox>(g, f); }, along_z},
        {"vortex", "a breathing vortex tube circling the axis, over weak turbulence",
         [](const Grid& g, int f) { return std::make_unique<RotatingVortex>(g, f); }, along_z},
    };
}

}  // namespace loopfield::stationary
