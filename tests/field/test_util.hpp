// Helpers shared by the field tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"

namespace loopfield::test {

inline double max_speed(const std::vector<Frame>& frames) {
    double m = 0.0;
    for (const Frame& f : frames)
        for (const glm::vec3& v : f) m = std::max(m, std::sqrt(double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z));
    return m;
}

/// Largest vector error over every voxel and frame, absolute.
inline double max_error(const std::vector<Frame>& a, const std::vector<Frame>& b) {
    double m = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
        for (std::size_t i = 0; i < a[k].size(); ++i) {
            const glm::dvec3 d = glm::dvec3(a[k][i]) - glm::dvec3(b[k][i]);
            m = std::max(m, std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z));
        }
    return m;
}

/// Runs f and expects a loopfield::Error whose message contains every one of `parts`.
template <class F>
void expect_error(F&& f, std::initializer_list<const char*> parts) {
    try {
        f();
        ADD_FAILURE() << "expected loopfield::Error mentioning '" << *parts.begin() << "'";
    } catch (const Error& e) {
        const std::string what = e.what();
        for (const char* p : parts) EXPECT_NE(what.find(p), std::string::npos) << "message: " << what << "\nmissing: " << p;
    }
}

/// Trilinear in space, linear in time, from dense frames: the reference of DESIGN.md.
inline glm::dvec3 dense_sample(const Grid& g, const std::vector<Frame>& frames, double t, glm::dvec3 p, bool zero_border) {
    const int K = int(frames.size());
    double tau = std::fmod(t, double(K));
    if (tau < 0) tau += K;
    if (!(tau < K)) tau = 0;
    const int f0 = std::min(int(tau), K - 1), f1 = (f0 + 1) % K;
    const double w = tau - f0;
    if (zero_border) {
        const glm::dvec3 lo = g.bounds_min(), hi = g.bounds_max();
        for (int a = 0; a < 3; ++a)
            if (p[a] < lo[a] || p[a] > hi[a]) return glm::dvec3(0.0);
    }
    const glm::dvec3 u = g.continuous_index(p);
    int i0[3], i1[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        const double c = std::clamp(u[a], 0.0, double(g.dims[a] - 1));
        i0[a] = std::min(int(std::floor(c)), std::max(g.dims[a] - 2, 0));
        i1[a] = std::min(i0[a] + 1, g.dims[a] - 1);
        f[a] = c - i0[a];
    }
    auto at = [&](int k, int x, int y, int z) { return glm::dvec3(frames[std::size_t(k)][g.index(x, y, z)]); };
    glm::dvec3 r(0.0);
    for (int k = 0; k < 2; ++k) {
        const int fr = k ? f1 : f0;
        glm::dvec3 v(0.0);
        for (int c = 0; c < 8; ++c) {
            const double wx = (c & 1) ? f[0] : 1 - f[0], wy = (c & 2) ? f[1] : 1 - f[1], wz = (c & 4) ? f[2] : 1 - f[2];
            v += wx * wy * wz * at(fr, (c & 1) ? i1[0] : i0[0], (c & 2) ? i1[1] : i0[1], (c & 4) ? i1[2] : i0[2]);
        }
        r += (k ? w : 1 - w) * v;
    }
    return r;
}

inline Grid small_grid(int nx, int ny, int nz, double h = 0.5, glm::dvec3 origin = {-1.0, 2.0, 0.25}) {
    Grid g;
    g.dims = {nx, ny, nz};
    g.voxel_size = h;
    g.origin = origin;
    return g;
}

}  // namespace loopfield::test
