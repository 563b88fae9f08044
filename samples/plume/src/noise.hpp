// Seeded, smooth space-time value noise for the plume's source (counter-based, so any thread may evaluate it).
#pragma once

#include <cmath>
#include <cstdint>

namespace loopfield {
namespace plume {
namespace detail {

class SourceNoise {
public:
    /// Features `scale` world units wide, decorrelating over `period` seconds.
    SourceNoise(std::uint64_t seed, double scale, double period) : seed_(seed), scale_(scale), period_(period) {}

    /// A value in [-1, 1] at horizontal world position (x, y) and time t, for independent `channel`s.
    float operator()(int channel, double x, double y, double t) const {
        // Two octaves; the second is twice as fine and fast and half as strong.
        return float((2.0 / 3.0) * octave(channel, x / scale_, y / scale_, t / period_) +
                     (1.0 / 3.0) * octave(channel + 1000, 2.0 * x / scale_, 2.0 * y / scale_, 2.0 * t / period_));
    }

private:
    static std::uint64_t mix(std::uint64_t z) {  // splitmix64's finaliser
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double lattice(int channel, std::int64_t i, std::int64_t j, std::int64_t k) const {
        std::uint64_t h = mix(seed_ + 0x9e3779b97f4a7c15ull);
        h = mix(h ^ std::uint64_t(channel));
        h = mix(h ^ std::uint64_t(i));
        h = mix(h ^ std::uint64_t(j));
        h = mix(h ^ std::uint64_t(k));
        return double(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;  // 53 bits -> [-1, 1)
    }
    static double fade(double f) { return f * f * f * (f * (f * 6.0 - 15.0) + 10.0); }
    double octave(int channel, double x, double y, double t) const {
        const double fx = std::floor(x), fy = std::floor(y), ft = std::floor(t);
        const auto i = std::int64_t(fx), j = std::int64_t(fy), k = std::int64_t(ft);
        const double u = fade(x - fx), v = fade(y - fy), w = fade(t - ft);
        double value = 0.0;
        for (int c = 0; c < 8; ++c) {
            const int di = c & 1, dj = (c >> 1) & 1, dk = c >> 2;
            const double weight = (di ? u : 1 - u) * (dj ? v : 1 - v) * (dk ? w : 1 - w);
            value += weight * lattice(channel, i + di, j + dj, k + dk);
        }
        return value;
    }

    std::uint64_t seed_;
    double scale_, period_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
