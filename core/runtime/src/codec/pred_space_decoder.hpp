// `pred`'s spatial decoder: one frame's values rebuilt from its codes (or, in format 1.3, its
// details), level by level in the coding order of its spatial scheme (pred_common.hpp), with the
// kernels of pred_kernels.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "pred_common.hpp"
#include "pred_kernels.hpp"

namespace loopfield::detail::pred {

/// The spatial scheme of a unit's codes, by format: 1.0 (plain taps, z then y then x at each
/// level), 1.1 (faces, z then y then x) and 1.2 (faces, x then y then z: traverse_space).
enum class SpaceScheme { plain_zyx, faces_zyx, faces_xyz };

/// Spatial reconstruction of one frame (AoS: its residual before format 1.3, its values since)
/// from its codes or details, in the order of its scheme, with the branches on the
/// interpolation kind hoisted out of the rows.
/// `Checked`: the frame has codes that go to the side streams, handled by special(value
/// pointer, prediction, code, code index); otherwise every code is a bin index.
template <bool Checked, class Special, class Coef = std::int8_t>
class SpaceDecoder {
public:
    /// `coefs`: the frame's codes (Coef int8: bin indices) or its details (Coef float, format
    /// 1.3's time-predicted frames); with details, `codes` tells where the special codes are.
    SpaceDecoder(float* rr, const Coef* coefs, float twoe, Special& special, const std::int8_t* codes = nullptr)
        : rr_(rr), ci_(coefs), codes_(coefs), twoe_(twoe), special_(special), special_codes_(codes) {
        if constexpr (std::is_same_v<Coef, std::int8_t>) special_codes_ = coefs;
    }

    /// `row`, `slice`: floats between rows and slices of rr (0: nx x ny x nz packed).
    void run(int nx, int ny, int nz, SpaceScheme scheme, std::size_t row = 0, std::size_t slice = 0) {
        const SpacePlan plan = space_plan(nx, ny, nz, scheme != SpaceScheme::plain_zyx);
        for (int c = 0; c < 3; ++c) value(rr_ + c, 0.0f, ci_ + c);
        ci_ += 3;
        sy_ = row ? std::ptrdiff_t(row) : 3 * std::ptrdiff_t(nx);
        sz_ = slice ? std::ptrdiff_t(slice) : sy_ * ny;
        // A voxel coded at a level depends only on voxels known before it (and special codes are
        // looked up by their index), so the rows of one tap are done together, whatever the code
        // order, with the tap held in registers. Along z and y one tap serves whole rows of known
        // x: evenly spaced, then the far face; in format 1.2's order these rows are every x at
        // the finest level (3/4 of a brick's voxels) and contiguous.
        for (int l = 0; l < plan.x.levels(); ++l) {
            if (scheme == SpaceScheme::faces_xyz) {
                const KnownX after(plan.x.known_after(l), plan.x.uniform_after(l));
                x_pass(plan.x, l, plan.z.known_before(l), plan.y.known_before(l));
                y_pass(plan.y.coded(l), plan.z.known_before(l), after);
                z_pass(plan.z.coded(l), plan.y.known_after(l), after);
            } else {
                const KnownX before(plan.x.known_before(l), plan.x.uniform_before(l));
                z_pass(plan.z.coded(l), plan.y.known_before(l), before);
                y_pass(plan.y.coded(l), plan.z.known_after(l), before);
                x_pass(plan.x, l, plan.z.known_after(l), plan.y.known_after(l));
            }
        }
    }

private:
    /// Known positions on x: the first `even` evenly spaced, then (at most one) the far face.
    struct KnownX {
        KnownX(const std::vector<int>& positions, int evenly_spaced)
            : xs(positions), even(evenly_spaced), tail(std::size_t(evenly_spaced) < positions.size()),
              contiguous(!tail && even > 1 && xs[1] == 1) {}
        const std::vector<int>& xs;
        int even;
        bool tail;
        bool contiguous;  // every x: a row is 3 nx consecutive floats
    };
    /// Points coded along z at the taps tz, in rows of known x at the known y; codes in order
    /// z, y, x.
    void z_pass(const std::vector<Tap>& tz, const std::vector<int>& ys, const KnownX& xr) {
        const std::size_t x_codes = 3 * xr.xs.size();
        for (const Tap& t : tz)
            by_kind(t, [&](auto kind) {
                known_x_rows<kind.value>(t, rr_ + t.pos * sz_, ys.data(), ys.size(), sy_, sz_, xr, ci_, x_codes);
            });
    }
    /// Points coded along y at the taps ty, in rows of known x at the known z; codes in order
    /// z, y, x, done y first.
    void y_pass(const std::vector<Tap>& ty, const std::vector<int>& zs, const KnownX& xr) {
        const std::size_t x_codes = 3 * xr.xs.size();
        const Coef* codes = ci_;
        for (std::size_t j = 0; j < ty.size(); ++j)
            by_kind(ty[j], [&](auto kind) {
                known_x_rows<kind.value>(ty[j], rr_ + ty[j].pos * sy_, zs.data(), zs.size(), sz_, sy_, xr,
                                         codes + j * x_codes, ty.size() * x_codes);
            });
        ci_ = codes + zs.size() * ty.size() * x_codes;
    }
    /// Points coded along x at level l, in every row of the known z and y: runs of the same
    /// evenly spaced kind, and each general tap alone.
    void x_pass(const AxisPlan& px, int l, const std::vector<int>& zs, const std::vector<int>& ys) {
        const std::vector<Tap>& tx = px.coded(l);
        const std::size_t per_row = 3 * tx.size();
        const Coef* codes = ci_;
        for (const AxisPlan::Run& run : px.runs(l)) {
            const Tap& t = tx[run.first];
            by_kind(t, [&](auto kind) { x_run<kind.value>(t, run, zs, ys, codes, per_row); });
        }
        ci_ = codes + per_row * zs.size() * ys.size();
    }
    template <Kind K>
    struct KindTag {
        static constexpr Kind value = K;
    };
    /// Calls f(KindTag<t.kind>{}): one switch per tap, its rows compiled for its kind.
    template <class F>
    static void by_kind(const Tap& t, F&& f) {
        switch (t.kind) {
            case Kind::cubic: f(KindTag<Kind::cubic>{}); break;
            case Kind::linear: f(KindTag<Kind::linear>{}); break;
            case Kind::copy: f(KindTag<Kind::copy>{}); break;
            case Kind::general: f(KindTag<Kind::general>{}); break;
        }
    }
    /// The rows of known x at tap t (coded along z or y, neighbours `unit` floats per position),
    /// one per `outer` position (`outer_stride` floats apart); the first row's codes at `codes`,
    /// the next ones `codes_stride` further. Leaves ci_ after the last row's codes.
    template <Kind K>
    void known_x_rows(const Tap& t, float* base, const int* outer, std::size_t outer_count,
                      std::ptrdiff_t outer_stride, std::ptrdiff_t unit, const KnownX& xr, const Coef* codes,
                      std::size_t codes_stride) {
        const std::ptrdiff_t vstep = xr.even > 1 ? 3 * std::ptrdiff_t(xr.xs[1]) : 0;
        for (std::size_t i = 0; i < outer_count; ++i, codes += codes_stride) {
            float* first = base + outer[i] * outer_stride;
            ci_ = codes;
            if (xr.contiguous)
                contiguous_row<K>(t, first, 3 * std::size_t(xr.even), unit);
            else
                row<K, false>(t, first, vstep, xr.even, unit, xr.tail ? first + 3 * xr.xs.back() : nullptr);
        }
    }
    /// A row of every x: `floats` consecutive values, each predicted by tap t from its
    /// neighbours `unit` floats per position (other rows). The whole row in one kernel as if
    /// every code were a bin, then each special code's value from its prediction again
    /// (predict_one: the kernel's operations, so the same bits).
    template <Kind K>
    void contiguous_row(const Tap& t, float* a, std::size_t floats, std::ptrdiff_t unit) {
        if constexpr (std::is_same_v<Coef, float>)
            predict_row(a, floats, unit, t, ci_);
        else
            predict_row(a, floats, unit, t, ci_, twoe_);
        if constexpr (Checked)
            for_each_special(&special_codes_[ci_ - codes_], floats, [&](std::size_t j) {
                special_(a + j, predict_one<K>(a + j, unit, t), code_at(ci_ + j), std::size_t(ci_ + j - codes_));
            });
        ci_ += floats;
    }
    static bool special_code(std::int8_t c) { return c <= code_exact; }
    /// The code at a coefficient.
    std::int8_t code_at(const Coef* c) const { return special_codes_[c - codes_]; }
    void value(float* a, float pred, const Coef* coef) {
        if (Checked && special_code(code_at(coef)))
            special_(a, pred, code_at(coef), std::size_t(coef - codes_));
        else if constexpr (std::is_same_v<Coef, float>)
            *a = pred + *coef;
        else
            *a = pred + float(*coef) * twoe_;
    }
#if defined(__SSE2__)
    /// Stores a voxel: prediction p plus its codes' bins or its details; special codes through
    /// special_. `wide`: the float after the voxel is free (a voxel coded later), so one store
    /// will do.
    void store_voxel(float* a, __m128 p, const Coef* c, __m128 twoe, bool wide) {
        __m128 v;
        if constexpr (std::is_same_v<Coef, float>)
            v = _mm_add_ps(p, _mm_loadu_ps(c));
        else
            v = _mm_add_ps(p, _mm_mul_ps(codes_to_floats(c), twoe));
        if (wide)
            _mm_storeu_ps(a, v);
        else
            store3(a, v);
        if constexpr (Checked) {
            bool any = false;
            for (int k = 0; k < 3; ++k) any |= special_code(code_at(c + k));
            if (!any) return;
            float pred[4];
            _mm_storeu_ps(pred, p);
            for (int k = 0; k < 3; ++k)
                if (special_code(code_at(c + k))) special_(a + k, pred[k], code_at(c + k), std::size_t(c + k - codes_));
        }
    }
#endif
    /// One run of x taps in every row of the pass; the rows' codes are `per_row` apart.
    template <Kind K>
    void x_run(const Tap& t, const AxisPlan::Run& run, const std::vector<int>& zs, const std::vector<int>& ys,
               const Coef* codes, std::size_t per_row) {
        const std::ptrdiff_t vstep = 6 * std::ptrdiff_t(t.s);
        const Coef* ci = codes + 3 * run.first;
        for (const int z : zs)
            for (const int y : ys) {
                ci_ = ci;
                row<K, true>(t, rr_ + y * sy_ + z * sz_ + 3 * t.pos, vstep, run.count, 3);
                ci += per_row;
            }
    }
    /// `count` voxels `vstep` floats apart from `a`, then the one at `tail` (if any), each
    /// predicted by tap t with neighbours `unit` floats per position, along x or (a row of
    /// known x) along z or y. In such a row the float after each voxel but the last belongs
    /// to a voxel of odd x, coded later and read by nobody before: its store may cover it.
    template <Kind K, bool AlongX>
    void row(const Tap& t, float* a, std::ptrdiff_t vstep, int count, std::ptrdiff_t unit, float* tail = nullptr) {
        const Coef* ci = ci_;
        auto each = [&](auto&& one) {
            for (int v = 0; v < count; ++v, a += vstep, ci += 3) one(a, ci, !AlongX && v + 1 < count);
            if (tail) one(tail, ci, false), ci += 3;
            ci_ = ci;
        };
#if defined(__SSE2__)
        if constexpr (K == Kind::general) {  // a local copy of the tap: the stores may alias anything
            const __m128 twoe = _mm_set1_ps(twoe_);
            const GeneralTapSse<AlongX> predict(t, unit);
            each([&](float* p, const Coef* c, bool wide) { store_voxel(p, predict(p), c, twoe, wide); });
            return;
        }
        if constexpr (K != Kind::general) {  // a voxel's three components in one register
            const __m128 twoe = _mm_set1_ps(twoe_);
            const std::ptrdiff_t step = K == Kind::copy ? t.off[0] * unit : std::ptrdiff_t(t.s) * unit;
            each([&](float* p, const Coef* c, bool wide) {
                store_voxel(p, predict_sse<K, AlongX>(p, step), c, twoe, wide);
            });
            return;
        }
#endif
        each([&](float* p, const Coef* c, bool) {
            const float p0 = predict_one<K>(p, unit, t), p1 = predict_one<K>(p + 1, unit, t),
                        p2 = predict_one<K>(p + 2, unit, t);
            value(p, p0, c);
            value(p + 1, p1, c + 1);
            value(p + 2, p2, c + 2);
        });
    }

    float* rr_;
    std::ptrdiff_t sy_ = 0, sz_ = 0;  // floats between rows, slices
    const Coef* ci_;     // the next row's coefficients
    const Coef* codes_;  // the frame's first coefficient
    float twoe_;
    Special& special_;
    const std::int8_t* special_codes_;  // the frame's codes, where Checked looks for special ones
};

}  // namespace loopfield::detail::pred
