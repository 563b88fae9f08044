// `pred`: what its encoder (core/bake/src/codec/pred_encode.cpp) and decoder (pred_decode.cpp)
// share: the codes, the coding order in space and time, and the predictions.
//
// `pred`: error-bounded prediction coding of one unit, in the manner of SZ3.
//
// The unit's frames are visited in a dyadic order (0, then the odd multiples of each power
// of two, coarse to fine). Each frame is coded by a dyadic scheme in 3D (along x, then y, then z, at each
// level; format 1.1's z, y, x order measured 8-14 % larger on the demo plume and the
// turbulent field), with the brick's far faces coded first so that every point has known
// neighbours on both sides: cubic interpolation inside, Lagrange through the nearest
// known points next to the faces (format 1.0's scheme copied the left neighbour at
// the far faces; at 16^3 bricks that cost 10 % of the ratio on turbulent fields).
// A value's detail is its difference from that spatial prediction. Time prediction (format 1.3)
// is of the details: a frame's are predicted by the linear interpolation of those of its two
// neighbours at distance s coded before it (or a copy of the earlier one at the group's end).
// Space and time are linear, so this predicts as well as interpolating the reconstructed
// frames (format 1.2) did, but a frame that others are predicted from needs no spatial pass
// when only they are decoded: decode_frame 1.3x faster on the demo plume, 1.1x on the
// turbulent field. Each detail is quantised to a bin of width 2e around its prediction, so every
// component is within e of the original; a value whose bin index is large goes to
// a varint side stream, one that float rounding would push past e is stored exactly.
// The bound is on the vector, |error| <= sqrt(3) e, so the encoder quantises the
// three components of a voxel together: among the nearest bins and the bins one step
// nearer zero it picks the cheapest choice whose vector error is within the bound
// (often all zero where per-component rounding would not be). The decoder does not
// need to know. Per frame the encoder keeps time prediction only when it saves enough bits
// for the frames it adds to a one-frame decode.
//
// Each frame's codes and side values are one zstd frame of their own (without the magic number),
// so decoding one frame reads only the frames it was predicted from (at most
// log2(frames_per_group) + 1), which keeps decode_frame cheap. Per-frame entropy tables cost
// little (1-5 % of the ratio on the demo plume; on the turbulent field they gain 1 %, since
// intra-coded and time-predicted frames have different statistics).
//
// Payload (unit modes detail_frames_xyz, 1.3, coded_frames_xyz, 1.2, and coded_frames, 1.1): [nt flag bytes], then per frame in coding order
// varint stream bytes, varint varint_bytes, varint exact_count; then the frames' streams in coding
// order, each decompressing to [codes, 1 byte per value, components of a voxel together][varints]
// [exact float32s]; a frame whose codes are all zero has no stream (its three sizes are 0).
// Format 1.0's units (mode coded) hold one zstd frame for the whole unit,
// [nt flag bytes][all codes][varints][exacts] after two varints; pred_decode_single_stream reads
// them, stopping after the zstd blocks it needs (the block-by-block API, exported by the shared
// library since zstd 1.0).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "unit_codec.hpp"

namespace loopfield::detail::pred {

constexpr int code_min = -126, code_max = 127;
constexpr std::int8_t code_varint = -128;      // bin index in the varint stream
constexpr std::int8_t code_exact = -127;       // value in the exact stream
constexpr double varint_limit = 1073741824.0;  // 2^30
constexpr double time_saving_per_added_frame = 0.1;  // see pred_encode

struct V3 {
    float c[3];
};

inline int top_stride(int n) {
    int s = 1;
    while (s * 2 < n) s *= 2;
    return s;
}

/// How a position on one axis is predicted from positions known before its level: a copy of
/// one, the mean of those at -s and +s, the cubic through -3s, -s, +s, +3s, or (next to the far
/// face, in the faces scheme) the Lagrange polynomial through the 2 to 4 nearest known ones.
enum class Kind : std::uint8_t { copy, linear, cubic, general };
struct Tap {
    int pos = 0, s = 1;  // position on the axis, stride of its level
    Kind kind = Kind::copy;
    int taps = 0;               // general: how many neighbours
    int off[4] = {0, 0, 0, 0};  // copy: off[0]; general: neighbour positions - pos
    float w[4] = {0, 0, 0, 0};  // general: their weights, summed in this order
};

/// The coding order along one axis of n voxels, level by level. Level 0 holds the far face
/// (position n - 1, a copy of 0) in the faces scheme and nothing in the plain one; level
/// l >= 1 has stride s = top >> (l - 1) and codes the odd multiples of s (below n - 1 with
/// faces). Plain is format 1.0's scheme, whose far positions are copies of their left
/// neighbour; with faces known from the start, every position has a neighbour on each side.
class AxisPlan {
public:
    AxisPlan(int n, int top, bool faces) {
        const auto known = [&](int s) {  // positions known once the level of stride s is coded
            std::vector<int> k;
            for (int p = 0; p < n; ++p)
                if (p % s == 0 || (faces && p == n - 1)) k.push_back(p);
            return k;
        };
        std::vector<Tap> face;
        if (faces && n > 1) {
            Tap t;
            t.pos = n - 1;
            t.off[0] = -(n - 1);
            face.push_back(t);
        }
        coded_.push_back(face);
        before_.push_back({0});
        after_.push_back(known(n));  // 0, and the far face
        for (int s = top; s >= 1; s /= 2) {
            std::vector<Tap> taps;
            for (int i = s; i < (faces ? n - 1 : n); i += 2 * s) taps.push_back(faces ? faces_tap(i, s, n) : plain_tap(i, s, n));
            coded_.push_back(taps);
            before_.push_back(known(2 * s));
            after_.push_back(known(s));
        }
        for (const std::vector<Tap>& taps : coded_) {  // runs of one evenly spaced kind; general taps alone
            std::vector<Run> runs;
            for (std::size_t k = 0; k < taps.size(); ++k) {
                const bool joins = !runs.empty() && taps[k].kind != Kind::general &&
                                   taps[k].kind == taps[runs.back().first].kind &&
                                   taps[k].off[0] == taps[runs.back().first].off[0];
                if (joins)
                    ++runs.back().count;
                else
                    runs.push_back({k, 1});
            }
            runs_.push_back(runs);
        }
        for (std::size_t l = 0; l < before_.size(); ++l) {  // leading multiples of the level's 2s (before), s (after)
            const int s = l == 0 ? n : top >> (l - 1);
            uniform_before_.push_back(leading_multiples(before_[l], l == 0 ? n : 2 * s));
            uniform_after_.push_back(leading_multiples(after_[l], s));
        }
    }
    int levels() const { return int(coded_.size()); }
    const std::vector<Tap>& coded(int l) const { return coded_[std::size_t(l)]; }
    /// The taps of level l as runs of one evenly spaced kind (2s apart), each general tap alone.
    struct Run {
        std::size_t first;
        int count;
    };
    const std::vector<Run>& runs(int l) const { return runs_[std::size_t(l)]; }
    /// Positions known before level l (where the other axes' passes of level l run).
    const std::vector<int>& known_before(int l) const { return before_[std::size_t(l)]; }
    /// How many of those are 0, 2s, 4s, ... (evenly spaced, then the far face if it is not).
    int uniform_before(int l) const { return uniform_before_[std::size_t(l)]; }
    /// Positions known once level l is coded, and how many of them are 0, s, 2s, ...
    const std::vector<int>& known_after(int l) const { return after_[std::size_t(l)]; }
    int uniform_after(int l) const { return uniform_after_[std::size_t(l)]; }

private:
    static int leading_multiples(const std::vector<int>& positions, int stride) {
        int u = 0;
        while (u < int(positions.size()) && positions[std::size_t(u)] == u * stride) ++u;
        return u;
    }
    static Tap plain_tap(int i, int s, int n) {
        Tap t;
        t.pos = i, t.s = s;
        t.kind = i + s >= n ? Kind::copy : i >= 3 * s && i + 3 * s < n ? Kind::cubic : Kind::linear;
        t.off[0] = -s;
        return t;
    }
    static Tap faces_tap(int i, int s, int n) {
        int pts[4], c = 0;
        if (i >= 3 * s) pts[c++] = i - 3 * s;
        pts[c++] = i - s;
        const int r1 = std::min(i + s, n - 1);
        pts[c++] = r1;
        if (r1 < n - 1) pts[c++] = std::min(r1 + 2 * s, n - 1);
        Tap t;
        t.pos = i, t.s = s;
        if (c == 4 && pts[3] == i + 3 * s && pts[0] == i - 3 * s) {
            t.kind = Kind::cubic;
        } else if (c == 2 && pts[1] == i + s) {
            t.kind = Kind::linear;
        } else {
            t.kind = Kind::general;
            t.taps = c;
            for (int j = 0; j < c; ++j) {
                double w = 1.0;
                for (int k = 0; k < c; ++k)
                    if (k != j) w *= double(i - pts[k]) / double(pts[j] - pts[k]);
                t.off[j] = pts[j] - i;
                t.w[j] = float(w);
            }
        }
        return t;
    }
    std::vector<std::vector<Tap>> coded_;
    std::vector<std::vector<Run>> runs_;
    std::vector<std::vector<int>> before_, after_;
    std::vector<int> uniform_before_, uniform_after_;
};

/// The three axes of a brick in one scheme, built once per thread and shape.
struct SpacePlan {
    const AxisPlan &x, &y, &z;
};
inline const AxisPlan& axis_plan(int n, int top, bool faces) {
    thread_local std::unique_ptr<AxisPlan> plans[2][7][65];  // faces, log2(top), n (bricks are at most 64)
    int lt = 0;
    while ((1 << lt) < top) ++lt;
    std::unique_ptr<AxisPlan>& p = plans[faces ? 1 : 0][lt][n];
    if (!p) p = std::make_unique<AxisPlan>(n, top, faces);
    return *p;
}
inline SpacePlan space_plan(int nx, int ny, int nz, bool faces) {
    const int top = top_stride(std::max({nx, ny, nz}));
    return {axis_plan(nx, top, faces), axis_plan(ny, top, faces), axis_plan(nz, top, faces)};
}

/// The prediction of one value at a from its neighbours `unit` floats apart per position.
template <Kind K>
inline float predict_one(const float* a, std::ptrdiff_t unit, const Tap& t) {
    const std::ptrdiff_t step = std::ptrdiff_t(t.s) * unit;
    if constexpr (K == Kind::cubic) {
        return (-a[-3 * step] + 9.0f * a[-step] + 9.0f * a[step] - a[3 * step]) * 0.0625f;
    } else if constexpr (K == Kind::linear) {
        return 0.5f * (a[-step] + a[step]);
    } else if constexpr (K == Kind::copy) {
        return a[t.off[0] * unit];
    } else {
        float v = t.w[0] * a[t.off[0] * unit];
        for (int j = 1; j < t.taps; ++j) v += t.w[j] * a[t.off[j] * unit];
        return v;
    }
}

/// The prediction of the vector at a (AoS, 3 floats per voxel).
inline V3 interpolate(const float* a, std::ptrdiff_t unit, const Tap& t) {
    V3 p;
    for (int c = 0; c < 3; ++c) switch (t.kind) {
            case Kind::cubic: p.c[c] = predict_one<Kind::cubic>(a + c, unit, t); break;
            case Kind::linear: p.c[c] = predict_one<Kind::linear>(a + c, unit, t); break;
            case Kind::copy: p.c[c] = predict_one<Kind::copy>(a + c, unit, t); break;
            case Kind::general: p.c[c] = predict_one<Kind::general>(a + c, unit, t); break;
        }
    return p;
}

/// Visits every voxel of an nx x ny x nz AoS array once, coarse to fine, in the faces scheme,
/// with the spatial prediction from voxels visited before: visit(voxel index, prediction). Per
/// level: points coded on x (at the known y, z), then on y, then on z (format 1.2's order).
template <class Visit>
inline void traverse_space(float* a, int nx, int ny, int nz, Visit&& visit) {
    const SpacePlan plan = space_plan(nx, ny, nz, true);
    visit(std::size_t(0), V3{{0.0f, 0.0f, 0.0f}});
    const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * ny;
    for (int l = 0; l < plan.x.levels(); ++l) {
        for (const int z : plan.z.known_before(l))
            for (const int y : plan.y.known_before(l))
                for (const Tap& tx : plan.x.coded(l)) {
                    const std::size_t i = std::size_t(tx.pos + y * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3, tx));
                }
        for (const int z : plan.z.known_before(l))
            for (const Tap& ty : plan.y.coded(l))
                for (const int x : plan.x.known_after(l)) {
                    const std::size_t i = std::size_t(x + ty.pos * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3 * sy, ty));
                }
        for (const Tap& tz : plan.z.coded(l))
            for (const int y : plan.y.known_after(l))
                for (const int x : plan.x.known_after(l)) {
                    const std::size_t i = std::size_t(x + y * sy + tz.pos * sz);
                    visit(i, interpolate(a + 3 * i, 3 * sz, tz));
                }
    }
}

/// Voxels of a brick (faces scheme) visited before the finest level.
inline std::size_t coarse_voxels(const UnitShape& u) {
    const SpacePlan p = space_plan(u.nx, u.ny, u.nz, true);
    const int last = p.x.levels() - 1;
    return p.x.known_before(last).size() * p.y.known_before(last).size() * p.z.known_before(last).size();
}

/// Frames in coding order; lo/hi are the frames a frame is predicted from (-1: none).
struct TimeOrder {
    int order[64];
    int lo[64], hi[64];
    int count = 0;
    explicit TimeOrder(int nt) {
        order[count++] = 0;
        lo[0] = hi[0] = -1;
        for (int s = top_stride(nt); s >= 1 && nt > 1; s /= 2)
            for (int t = s; t < nt; t += 2 * s) {
                order[count++] = t;
                lo[t] = t - s;
                hi[t] = t + s < nt ? t + s : -1;
            }
    }
};

/// The time prediction of frame t (AoS frames of n floats each).
inline void predict_time(const TimeOrder& to, const float* frames, std::size_t n, int t, float* pt) {
    const float* a = frames + std::size_t(to.lo[t]) * n;
    if (to.hi[t] < 0) {
        std::copy(a, a + n, pt);
        return;
    }
    const float* b = frames + std::size_t(to.hi[t]) * n;
    for (std::size_t i = 0; i < n; ++i) pt[i] = 0.5f * (a[i] + b[i]);
}

}  // namespace loopfield::detail::pred
