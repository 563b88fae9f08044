// Synthetic looped velocity fields for the field tests and benchmarks. Every
// field is periodic in time with period K (frame K equals frame 0), like a baked loop.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "loopfield/error.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::synthetic {

inline constexpr double two_pi = 6.283185307179586;

/// Low-frequency travelling waves: smooth in space and time.
inline std::vector<Frame> smooth(const Grid& g, int K) {
    std::vector<Frame> frames(std::size_t(K), Frame(g.voxel_count()));
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const double ph = two_pi * double(k) / K;
                    const double u = double(x) / g.dims.x, v = double(y) / g.dims.y, w = double(z) / g.dims.z;
                    frames[std::size_t(k)][g.index(x, y, z)] =
                        glm::vec3(float(std::sin(two_pi * (u + 0.5 * w) + ph)), float(std::cos(two_pi * v + ph) * 0.7),
                                  float(0.5 + 0.3 * std::sin(two_pi * (u + v + w) - ph)));
                }
    return frames;
}

/// A sum of random Fourier modes with a Kolmogorov-like spectrum (amplitude ~ k^-5/6
/// per mode, i.e. energy ~ k^-5/3), each turning its phase an integer number of
/// times per loop: turbulent in space, periodic in time.
inline std::vector<Frame> turbulent(const Grid& g, int K, int modes = 48, std::uint32_t seed = 7) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    struct Mode {
        double kx, ky, kz, phase, amp[3];
        int speed;
    };
    std::vector<Mode> ms;
    for (int m = 0; m < modes; ++m) {
        Mode md;
        const double kmag = 1.0 + 11.0 * uni(rng);
        const double th = std::acos(2.0 * uni(rng) - 1.0), ph = two_pi * uni(rng);
        md.kx = kmag * std::sin(th) * std::cos(ph);
        md.ky = kmag * std::sin(th) * std::sin(ph);
        md.kz = kmag * std::cos(th);
        md.phase = two_pi * uni(rng);
        for (double& a : md.amp) a = (2.0 * uni(rng) - 1.0) * std::pow(kmag, -5.0 / 6.0);
        md.speed = 1 + int(kmag / 4.0);
        ms.push_back(md);
    }
    std::vector<Frame> frames(std::size_t(K), Frame(g.voxel_count()));
    const double L = double(std::max({g.dims.x, g.dims.y, g.dims.z}));
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    double v[3] = {0, 0, 0};
                    for (const Mode& md : ms) {
                        const double s = std::sin(two_pi * (md.kx * x + md.ky * y + md.kz * z) / L + md.phase +
                                                  two_pi * md.speed * double(k) / K);
                        for (int c = 0; c < 3; ++c) v[c] += md.amp[c] * s;
                    }
                    frames[std::size_t(k)][g.index(x, y, z)] = glm::vec3(float(v[0]), float(v[1]), float(v[2]));
                }
    return frames;
}

/// A smoke-plume-like loop: a rising, swirling column with puffs travelling up once
/// per loop, zero velocity in the quiet air around it.
inline std::vector<Frame> plume(const Grid& g, int K) {
    std::vector<Frame> frames(std::size_t(K), Frame(g.voxel_count()));
    const double cx = 0.5 * g.dims.x, cy = 0.5 * g.dims.y, r0 = 0.1 * std::min(g.dims.x, g.dims.y);
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const double h = double(z) / g.dims.z;
                    const double r = r0 * (1.0 + 1.5 * h);
                    const double dx = x + 0.5 - cx - 2.0 * std::sin(two_pi * (h * 1.5 + double(k) / K)),
                                 dy = y + 0.5 - cy;
                    const double d2 = (dx * dx + dy * dy) / (r * r);
                    glm::vec3 v(0.0f);
                    if (d2 < 6.0) {
                        const double env = std::exp(-d2);
                        const double puff = 1.0 + 0.35 * std::sin(two_pi * (3.0 * h - double(k) / K));
                        const double up = 2.0 * env * puff;
                        const double swirl = 0.6 * env * std::sqrt(d2);
                        const double rr = std::sqrt(dx * dx + dy * dy) + 1e-9;
                        v = glm::vec3(float(-swirl * dy / rr + 0.2 * env * dx / r), float(swirl * dx / rr + 0.2 * env * dy / r),
                                      float(up));
                    }
                    frames[std::size_t(k)][g.index(x, y, z)] = v;
                }
    return frames;
}

/// Piecewise constant with jumps in space and in time.
inline std::vector<Frame> discontinuous(const Grid& g, int K) {
    std::vector<Frame> frames(std::size_t(K), Frame(g.voxel_count()));
    for (int k = 0; k < K; ++k)
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const bool a = (x + k) % 7 < 3, b = (y / 3 + z / 2) % 2 == 0;
                    frames[std::size_t(k)][g.index(x, y, z)] =
                        glm::vec3(a ? 1.0f : -1.0f, b ? 0.25f : 2.0f, a != b ? 0.0f : -3.0f);
                }
    return frames;
}

inline std::vector<Frame> constant(const Grid& g, int K, glm::vec3 v = {0.3f, -1.2f, 2.5f}) {
    return std::vector<Frame>(std::size_t(K), Frame(g.voxel_count(), v));
}

/// One non-zero voxel in one frame, everything else zero.
inline std::vector<Frame> single_voxel(const Grid& g, int K) {
    std::vector<Frame> frames = constant(g, K, glm::vec3(0.0f));
    frames[std::size_t(K / 2)][g.index(g.dims.x / 2, g.dims.y / 3, g.dims.z - 1)] = glm::vec3(0.5f, -4.0f, 1.0f);
    return frames;
}

/// The smooth field scaled by `scale` (very large and very small magnitudes).
inline std::vector<Frame> scaled(const Grid& g, int K, float scale) {
    std::vector<Frame> frames = turbulent(g, K, 16, 3);
    for (Frame& f : frames)
        for (glm::vec3& v : f) v *= scale;
    return frames;
}

/// The spectrum and motion of a StationaryTurbulence field.
struct TurbulenceParams {
    double wavelength_min = 4.0, wavelength_max = 50.0;  // voxels
    double energy_slope = -5.0 / 3.0;                    // E(k) ~ k^slope
    glm::dvec3 stretch{1.0, 1.0, 1.0};  // structures this many times longer along each axis
    glm::dvec3 wind{0.0, 0.0, 0.25};    // mean flow, voxels per frame; the modes are carried with it
    double intensity = 1.0;             // RMS speed of the fluctuation
    double time_scale = 1.0;            // multiplies every mode's own frequency
    int modes = 96;
    std::uint32_t seed = 11;
};

/// A statistically stationary turbulent flow, not periodic in time: a mean wind plus random
/// divergence-free Fourier modes (amplitude perpendicular to the wave vector) with continuous
/// wavenumbers, log-uniform between the params' wavelengths, and continuous temporal frequencies,
/// advected by the wind. Frames are made on demand, so any length and size can be measured; the
/// same params give the same frames.
class StationaryTurbulence final : public FrameSource {
public:
    StationaryTurbulence(const Grid& grid, int frames, const TurbulenceParams& params = {})
        : grid_(grid), frames_(frames), wind_(params.wind) {
        grid_.validate();
        std::mt19937 rng(params.seed);
        std::uniform_real_distribution<double> uni(0.0, 1.0);
        const double k_min = 1.0 / params.wavelength_max, k_max = 1.0 / params.wavelength_min;  // cycles per voxel
        // Log-uniform sampling weights modes by 1/k, so an amplitude ~ k^e gives E(k) ~ k^(2e - 1).
        const double amplitude_exponent = 0.5 * (params.energy_slope + 1.0);
        double energy = 0.0;
        for (int m = 0; m < params.modes; ++m) {
            Mode md;
            const double kmag = k_min * std::pow(k_max / k_min, uni(rng));
            const double th = std::acos(2.0 * uni(rng) - 1.0), ph = two_pi * uni(rng);
            const glm::dvec3 dir(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            md.k = two_pi * kmag * dir / params.stretch;
            // A random amplitude direction perpendicular to k: divergence-free.
            const glm::dvec3 normal = glm::normalize(md.k);
            glm::dvec3 a(uni(rng) - 0.5, uni(rng) - 0.5, uni(rng) - 0.5);
            a -= glm::dot(a, normal) * normal;
            md.amp = a / std::max(1e-9, glm::length(a)) * std::pow(kmag / k_min, amplitude_exponent);
            md.omega = params.time_scale * two_pi * (0.01 + 0.04 * uni(rng)) * std::pow(kmag / k_min, 2.0 / 3.0) / 3.0;
            md.phase = two_pi * uni(rng);
            energy += 0.5 * glm::dot(md.amp, md.amp);
            modes_.push_back(md);
        }
        const double scale = params.intensity / std::sqrt(energy);
        for (Mode& md : modes_) md.amp *= scale;
    }

    const Grid& grid() const override { return grid_; }
    double fps() const override { return 24.0; }
    int frame_count() const override { return frames_; }

    std::shared_ptr<const Frame> load(int index) override {
        if (index < 0 || index >= frames_) throw Error("stationary turbulence: frame " + std::to_string(index) + " out of range");
        auto frame = std::make_shared<Frame>(grid_.voxel_count(), glm::vec3(wind_));
        const glm::ivec3 n = grid_.dims;
        std::vector<double> cx(std::size_t(n.x) * 2), cy(std::size_t(n.y) * 2), cz(std::size_t(n.z) * 2);
        const double t = double(index);
        for (const Mode& md : modes_) {
            // e^{i (k . (x - wind t) + omega t + phase)} factored per axis.
            auto axis = [](std::vector<double>& c, int count, double k, double offset) {
                for (int i = 0; i < count; ++i) {
                    c[2 * std::size_t(i)] = std::cos(k * i + offset);
                    c[2 * std::size_t(i) + 1] = std::sin(k * i + offset);
                }
            };
            axis(cx, n.x, md.k.x, md.phase + md.omega * t - md.k.x * wind_.x * t);
            axis(cy, n.y, md.k.y, -md.k.y * wind_.y * t);
            axis(cz, n.z, md.k.z, -md.k.z * wind_.z * t);
            const glm::vec3 amp(md.amp);
            for (int z = 0; z < n.z; ++z)
                for (int y = 0; y < n.y; ++y) {
                    const double yzr = cy[2 * std::size_t(y)] * cz[2 * std::size_t(z)] - cy[2 * std::size_t(y) + 1] * cz[2 * std::size_t(z) + 1];
                    const double yzi = cy[2 * std::size_t(y)] * cz[2 * std::size_t(z) + 1] + cy[2 * std::size_t(y) + 1] * cz[2 * std::size_t(z)];
                    glm::vec3* row = frame->data() + grid_.index(0, y, z);
                    for (int x = 0; x < n.x; ++x) {
                        const double s = cx[2 * std::size_t(x)] * yzi + cx[2 * std::size_t(x) + 1] * yzr;  // Im(e^{i..})
                        row[x] += float(s) * amp;
                    }
                }
        }
        return frame;
    }

private:
    struct Mode {
        glm::dvec3 k, amp;
        double omega, phase;
    };
    Grid grid_;
    int frames_;
    glm::dvec3 wind_;
    std::vector<Mode> modes_;
};

/// By name: smooth, turbulent, plume, discontinuous, constant, single, large, small.
inline std::vector<Frame> make(const std::string& name, const Grid& g, int K) {
    if (name == "smooth") return smooth(g, K);
    if (name == "turbulent") return turbulent(g, K);
    if (name == "plume") return plume(g, K);
    if (name == "discontinuous") return discontinuous(g, K);
    if (name == "constant") return constant(g, K);
    if (name == "single") return single_voxel(g, K);
    if (name == "large") return scaled(g, K, 1e30f);
    if (name == "small") return scaled(g, K, 1e-30f);
    throw Error("synthetic field: unknown name '" + name +
                "' (smooth, turbulent, plume, discontinuous, constant, single, large, small)");
}

}  // namespace loopfield::synthetic
