// The Sampler: trilinear in space, linear in time, over a cache of decoded frames.
//
// The cache is `rows` dense frames laid out like the grid (3 floats per voxel, x fastest),
// filled brick by brick: tags[row][b] says which frame brick b's voxels in that row hold.
// Sampling is then dense trilinear sampling (no per-brick addressing, a stencil that
// straddles bricks costs nothing extra) plus a check of the stencil's brick tags. A miss
// decodes the brick's whole unit once, straight into the rows of its frames when they are
// consecutive (the usual case), through a scratch unit otherwise.
//
// Frame k lives in row row_of[k]. Frames k and k + 1 (mod K) never share a row, so the two
// frames a sample blends coexist; and a fill never overwrites, in any row, the other frame
// of the pair being sampled, so a batch's tags stay valid once checked.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#define LOOPFIELD_SAMPLER_SSE2 1
#endif

#include "field_impl.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/error.hpp"

namespace loopfield {

namespace {

/// The two frames a time blends, their cache rows and tag rows.
struct TimeSample {
    int frame0 = 0, frame1 = 0;  // in [0, K)
    float weight = 0.0f;         // of frame1
    const float* data0 = nullptr;
    const float* data1 = nullptr;
    const std::int32_t* tags0 = nullptr;
    const std::int32_t* tags1 = nullptr;
};

/// Where a point's 2x2x2 stencil lies: the first corner (floats into a frame), the steps to
/// the other corners, the fractions, and the bricks it touches.
struct Stencil {
    std::size_t offset, dx, dy, dz;
    float fx, fy, fz;
    std::size_t brick;                   // of the first corner
    std::size_t brick_dx, brick_dy, brick_dz;  // to the neighbouring bricks, 0 when not straddled
};

#ifdef LOOPFIELD_SAMPLER_SSE2
// Lane 3 of each load belongs to the next voxel and is ignored (the storage has 4 floats of slack).
inline __m128 lerp4(__m128 a, __m128 b, __m128 w) { return _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), w)); }

inline __m128 trilinear(const float* p, const Stencil& s, __m128 wx, __m128 wy, __m128 wz) {
    const __m128 c00 = lerp4(_mm_loadu_ps(p), _mm_loadu_ps(p + s.dx), wx);
    const __m128 c10 = lerp4(_mm_loadu_ps(p + s.dy), _mm_loadu_ps(p + s.dy + s.dx), wx);
    const __m128 c01 = lerp4(_mm_loadu_ps(p + s.dz), _mm_loadu_ps(p + s.dz + s.dx), wx);
    const __m128 c11 = lerp4(_mm_loadu_ps(p + s.dz + s.dy), _mm_loadu_ps(p + s.dz + s.dy + s.dx), wx);
    return lerp4(lerp4(c00, c10, wy), lerp4(c01, c11, wy), wz);
}
#else
inline float lerp1(float a, float b, float w) { return a + (b - a) * w; }

inline float trilinear(const float* p, const Stencil& s) {
    const float c00 = lerp1(p[0], p[s.dx], s.fx), c10 = lerp1(p[s.dy], p[s.dy + s.dx], s.fx);
    const float c01 = lerp1(p[s.dz], p[s.dz + s.dx], s.fx), c11 = lerp1(p[s.dz + s.dy], p[s.dz + s.dy + s.dx], s.fx);
    return lerp1(lerp1(c00, c10, s.fy), lerp1(c01, c11, s.fy), s.fz);
}
#endif

inline void prefetch(const float* p) {
#if defined(__GNUC__) || defined(__clang__)
    __builtin_prefetch(p);
#else
    (void)p;
#endif
}

/// Frees what std::calloc gave.
struct FreeDeleter {
    void operator()(float* p) const { std::free(p); }
};

}  // namespace

struct Sampler::Impl {
    std::shared_ptr<const Field> field;
    const Field::Impl* source = nullptr;  // decodes a unit with any output layout
    Border border = Border::clamp;
    glm::ivec3 dims;
    glm::dvec3 origin, bounds_max;
    double inv_h = 1.0;
    float origin_f[3] = {0, 0, 0}, inv_h_f = 1.0f, top_f[3] = {0, 0, 0};  // for prefetch addresses only
    int frame_count = 1, frames_per_group = 1, brick = 16, brick_shift = 4;
    glm::ivec3 bricks;
    std::size_t brick_count = 1;
    std::size_t row_y = 0, row_z = 0;  // floats between voxels along y and z
    std::size_t frame_floats = 0;      // one dense frame
    std::size_t rows = 2;
    std::vector<int> row_of;             // frame -> row
    std::vector<std::int32_t> tags;      // rows x bricks: frame + 1 held; 0 = nothing
    std::unique_ptr<float, FreeDeleter> storage;  // rows x frame_floats (+ slack), zero until filled
    std::vector<float> unit_scratch;     // one decoded unit, when it cannot go straight to its rows
    std::vector<std::int32_t> used;      // per brick: 1 + the later frame it was last sampled with
    int last_filled_in_use = -1;         // the frame fill_in_use last ran for
    std::uint64_t decodes = 0;

    float* row_data(std::size_t row) const { return storage.get() + row * frame_floats; }

    /// Brick b of frame f into row_of[f]. Never changes, in any row, what brick b holds of
    /// frame `keep` (the other frame of the pair being sampled), nor frame f itself.
    void fill(std::size_t b, int f, int keep) {
        const int group = f / frames_per_group, first = group * frames_per_group;
        const int frames = std::min(frames_per_group, frame_count - first);
        const int keep_row = row_of[std::size_t(keep)], f_row = row_of[std::size_t(f)];
        // A frame j of the group is stored unless its row is the row of f or keep (and j is not that frame).
        auto may_store = [&](int j) {
            const int r = row_of[std::size_t(j)];
            return j == f || j == keep || (r != keep_row && r != f_row);
        };
        const detail::UnitLayout& layout = source->layout;
        const glm::ivec3 at = layout.brick_coords(b) * brick;
        const std::size_t corner = 3 * std::size_t(at.x) + row_y * std::size_t(at.y) + row_z * std::size_t(at.z);
        const std::size_t unit = std::size_t(group) * brick_count + b;
        bool in_place = true;  // the group's rows are consecutive, and storing every frame is allowed
        for (int j = 0; j < frames && in_place; ++j)
            in_place = row_of[std::size_t(first + j)] == row_of[std::size_t(first)] + j && may_store(first + j);
        ++decodes;
        if (in_place) {
            // Untagged first: a decode that throws half way leaves no row claiming a frame it lost.
            for (int j = 0; j < frames; ++j) tags[std::size_t(row_of[std::size_t(first + j)]) * brick_count + b] = 0;
            source->decode(unit, row_data(std::size_t(row_of[std::size_t(first)])) + corner,
                           {row_y, row_z, frame_floats, true}, -1);  // the storage's slack: in place
            for (int j = 0; j < frames; ++j)
                tags[std::size_t(row_of[std::size_t(first + j)]) * brick_count + b] = first + j + 1;
            return;
        }
        // Through the scratch unit: frame f and the next ones of the group that fit (rows distinct
        // from each other and from f's, as many as there are rows), skipping what `may_store` forbids.
        const detail::UnitShape shape = layout.shape(b, group);
        const std::size_t ux = 3 * std::size_t(shape.nx), uy = ux * std::size_t(shape.ny),
                          uf = uy * std::size_t(shape.nz);
        unit_scratch.resize(uf * std::size_t(frames_per_group) + 4);  // + 4: decoded in place
        source->decode(unit, unit_scratch.data(), {ux, uy, uf, true}, -1);
        const int last = std::min(first + frames - 1, f + int(rows) - 1);
        for (int j = f; j <= last; ++j) {
            if (!may_store(j)) continue;
            const std::size_t row = std::size_t(row_of[std::size_t(j)]);
            float* dst = row_data(row) + corner;
            const float* src = unit_scratch.data() + std::size_t(j - first) * uf;
            for (int z = 0; z < shape.nz; ++z)
                for (int y = 0; y < shape.ny; ++y)
                    std::memcpy(dst + row_z * std::size_t(z) + row_y * std::size_t(y), src + uy * std::size_t(z) + ux * std::size_t(y),
                                ux * sizeof(float));
            tags[row * brick_count + b] = j + 1;
        }
    }

    /// On the first miss of frame f since another frame's: fills f for every brick in use at the
    /// frame before (sampled with it as the later frame, and holding it), one unit after the
    /// other. Time moving forward reaches a new group on every brick in use at about the same
    /// step; decoding them back to back keeps the decoder's state in cache and leaves the
    /// sampling undisturbed, where decoding each on its first sample would interleave the two.
    void fill_in_use(int f, int keep) {
        if (f == last_filled_in_use) return;
        last_filled_in_use = f;
        const int before = f == 0 ? frame_count - 1 : f - 1;
        const std::int32_t* had = tags.data() + std::size_t(row_of[std::size_t(before)]) * brick_count;
        const std::int32_t* has = tags.data() + std::size_t(row_of[std::size_t(f)]) * brick_count;
        for (std::size_t b = 0; b < brick_count; ++b)
            if (used[b] == before + 1 && had[b] == before + 1 && has[b] != f + 1) fill(b, f, keep);
    }

    TimeSample time_sample(double t) const {
        if (!std::isfinite(t)) throw Error("sampler: time " + std::to_string(t) + " is not finite");
        const double k = double(frame_count);
        double tau = std::fmod(t, k);
        if (tau < 0.0) tau += k;
        if (!(tau < k)) tau = 0.0;  // -tiny + K rounds to K, which is frame 0 of the next loop
        int f0 = int(tau);
        if (f0 >= frame_count) f0 = frame_count - 1;
        const int f1 = f0 + 1 == frame_count ? 0 : f0 + 1;
        TimeSample ts;
        ts.frame0 = f0;
        ts.frame1 = f1;
        ts.weight = float(tau - double(f0));
        const std::size_t r0 = std::size_t(row_of[std::size_t(f0)]), r1 = std::size_t(row_of[std::size_t(f1)]);
        ts.data0 = row_data(r0);
        ts.data1 = row_data(r1);
        ts.tags0 = tags.data() + r0 * brick_count;
        ts.tags1 = tags.data() + r1 * brick_count;
        return ts;
    }

    /// Continuous index on one axis, clamped to the voxel-centre range: base voxel, next voxel, fraction.
    static inline void axis(double u, int n, int& i0, int& i1, float& f) {
        const double top = double(n - 1);
        u = u > 0.0 ? (u < top ? u : top) : 0.0;  // NaN (from a NaN point) goes to 0 too
        i0 = int(u);
        if (i0 > n - 2) i0 = n > 1 ? n - 2 : 0;
        i1 = n > 1 ? i0 + 1 : 0;
        f = float(u - double(i0));
    }

    bool outside(double px, double py, double pz) const {
        return border == Border::zero && !(px >= origin.x && px <= bounds_max.x && py >= origin.y &&
                                           py <= bounds_max.y && pz >= origin.z && pz <= bounds_max.z);
    }

    Stencil locate(double px, double py, double pz) const {
        int x0, x1, y0, y1, z0, z1;
        Stencil s;
        axis((px - origin.x) * inv_h - 0.5, dims.x, x0, x1, s.fx);
        axis((py - origin.y) * inv_h - 0.5, dims.y, y0, y1, s.fy);
        axis((pz - origin.z) * inv_h - 0.5, dims.z, z0, z1, s.fz);
        s.offset = 3 * std::size_t(x0) + row_y * std::size_t(y0) + row_z * std::size_t(z0);
        s.dx = 3 * std::size_t(x1 - x0);
        s.dy = row_y * std::size_t(y1 - y0);
        s.dz = row_z * std::size_t(z1 - z0);
        const std::size_t bx = std::size_t(x0 >> brick_shift), by = std::size_t(y0 >> brick_shift),
                          bz = std::size_t(z0 >> brick_shift);
        const std::size_t nbx = std::size_t(bricks.x), nbxy = nbx * std::size_t(bricks.y);
        s.brick = bx + nbx * by + nbxy * bz;
        s.brick_dx = std::size_t((x1 >> brick_shift) != int(bx));
        s.brick_dy = std::size_t((y1 >> brick_shift) != int(by)) * nbx;
        s.brick_dz = std::size_t((z1 >> brick_shift) != int(bz)) * nbxy;
        return s;
    }

    /// Makes every brick of the stencil hold both frames of `ts`.
    void ensure(const Stencil& s, const TimeSample& ts) {
        const std::int32_t want0 = ts.frame0 + 1, want1 = ts.frame1 + 1;
        auto check = [&](std::size_t b) {
            if (ts.tags0[b] != want0) fill(b, ts.frame0, ts.frame1);
            if (ts.tags1[b] != want1) {
                fill_in_use(ts.frame1, ts.frame0);
                if (ts.tags1[b] != want1) fill(b, ts.frame1, ts.frame0);
            }
        };
        used[s.brick] = want1;
        check(s.brick);
        if ((s.brick_dx | s.brick_dy | s.brick_dz) == 0) return;
        for (int c = 1; c < 8; ++c)
            check(s.brick + ((c & 1) ? s.brick_dx : 0) + ((c & 2) ? s.brick_dy : 0) + ((c & 4) ? s.brick_dz : 0));
    }

    /// The stencil's value, blended in time; the stencil's bricks must hold both frames.
    void blend(const Stencil& s, const TimeSample& ts, float* out) const {
        const float* a = ts.data0 + s.offset;
        const float* b = ts.data1 + s.offset;
#ifdef LOOPFIELD_SAMPLER_SSE2
        const __m128 wx = _mm_set1_ps(s.fx), wy = _mm_set1_ps(s.fy), wz = _mm_set1_ps(s.fz);
        const __m128 v = lerp4(trilinear(a, s, wx, wy, wz), trilinear(b, s, wx, wy, wz), _mm_set1_ps(ts.weight));
        alignas(16) float lanes[4];
        _mm_store_ps(lanes, v);
        out[0] = lanes[0], out[1] = lanes[1], out[2] = lanes[2];
#else
        for (int c = 0; c < 3; ++c) out[c] = lerp1(trilinear(a + c, s), trilinear(b + c, s), ts.weight);
#endif
    }

    /// Starts loading the stencil of a point sampled a few points later (addresses only: a
    /// rough single-precision index is enough, and a wrong guess costs nothing but the load).
    void prefetch_point(const float* p, const TimeSample& ts) const {
        std::size_t offset = 0;
        const std::size_t stride[3] = {3, row_y, row_z};
        for (int a = 0; a < 3; ++a) {
            float u = (p[a] - origin_f[a]) * inv_h_f - 0.5f;
            u = u > 0.0f ? std::min(u, top_f[a]) : 0.0f;  // NaN to 0 too
            offset += stride[a] * std::size_t(int(u));
        }
        for (const float* base : {ts.data0 + offset, ts.data1 + offset}) {
            prefetch(base);
            prefetch(base + row_y);
            prefetch(base + row_z);
            prefetch(base + row_z + row_y);
        }
    }

    void sample_point(const TimeSample& ts, double px, double py, double pz, float* out) {
        if (outside(px, py, pz)) {
            out[0] = out[1] = out[2] = 0.0f;
            return;
        }
        const Stencil s = locate(px, py, pz);
        ensure(s, ts);
        blend(s, ts, out);
    }
};

Sampler::Sampler(std::shared_ptr<const Field> field, const SamplerOptions& options) : impl_(std::make_unique<Impl>()) {
    if (!field) throw Error("sampler: null field");
    if (options.border != Border::clamp && options.border != Border::zero)
        throw Error("sampler: unknown border mode " + std::to_string(int(options.border)));
    Impl& m = *impl_;
    m.field = std::move(field);
    m.source = &m.field->impl();
    m.border = options.border;
    const Grid& g = m.field->grid();
    m.dims = g.dims;
    m.origin = g.origin;
    m.bounds_max = g.bounds_max();
    m.inv_h = 1.0 / g.voxel_size;
    m.inv_h_f = float(m.inv_h);
    for (int a = 0; a < 3; ++a) {
        m.origin_f[a] = float(g.origin[a]);
        m.top_f[a] = float(std::max(g.dims[a] - 2, 0));
    }
    m.frame_count = m.field->frame_count();
    m.frames_per_group = m.field->frames_per_group();
    m.brick = m.field->brick();
    m.brick_shift = 0;
    while ((1 << m.brick_shift) < m.brick) ++m.brick_shift;
    m.bricks = m.field->brick_counts();
    m.brick_count = std::size_t(m.bricks.x) * std::size_t(m.bricks.y) * std::size_t(m.bricks.z);
    m.row_y = 3 * std::size_t(g.dims.x);
    m.row_z = m.row_y * std::size_t(g.dims.y);
    m.frame_floats = m.row_z * std::size_t(g.dims.z);

    // Rows: as many frames as the budget allows, at least 2, never more than K.
    const int K = m.frame_count, F = m.frames_per_group, groups = m.field->group_count();
    const std::size_t budget = options.cache_bytes / (m.frame_floats * sizeof(float));
    m.row_of.resize(std::size_t(K));
    // Frames k and k + 1 (mod K) must have different rows.
    auto neighbours_apart = [&] {
        for (int k = 0; k + 1 < K; ++k)
            if (m.row_of[std::size_t(k)] == m.row_of[std::size_t(k + 1)]) return false;
        return K == 1 || m.row_of[std::size_t(K - 1)] != m.row_of[0];
    };
    const std::size_t blocks = std::min<std::size_t>(budget / std::size_t(F), std::size_t(groups));
    if (blocks >= 2) {
        // Whole groups in blocks of F consecutive rows, group g in block g mod blocks: a unit decodes
        // straight into its rows, and a group never evicts its neighbours. When the last group would
        // share block 0 with group 0 (its successor in the loop), it takes block 1 if that is free of
        // its predecessor; otherwise the fills at the loop's seam go through the scratch unit, and a
        // last group of one frame takes the block's last row, away from frame 0.
        m.rows = blocks * std::size_t(F);
        for (int k = 0; k < K; ++k) {
            const int g0 = k / F;
            std::size_t block = std::size_t(g0) % blocks;
            if (g0 == groups - 1 && groups > 1 && block == 0 && blocks >= 3) block = 1;
            m.row_of[std::size_t(k)] = int(block * std::size_t(F)) + k % F;
        }
        if (K > 1 && m.row_of[std::size_t(K - 1)] == m.row_of[0]) m.row_of[std::size_t(K - 1)] = F - 1;
    }
    if (blocks < 2 || !neighbours_apart()) {
        // Frame k in row k mod rows. When K - 1 and 0 would share a row, 2 rows become 3, and with
        // 3 or more frame K - 1 moves to row 1 (apart from frame 0 in row 0 and K - 2 in the last).
        m.rows = std::max<std::size_t>(std::min<std::size_t>(budget, std::size_t(K)), 2);
        auto seam_shared = [&] { return K > int(m.rows) && (K - 1) % int(m.rows) == 0; };
        if (m.rows == 2 && seam_shared()) m.rows = 3;
        const bool seam = seam_shared();
        for (int k = 0; k < K; ++k) m.row_of[std::size_t(k)] = k % int(m.rows);
        if (seam) m.row_of[std::size_t(K - 1)] = 1;
    }
    m.tags.assign(m.rows * m.brick_count, 0);
    m.used.assign(m.brick_count, 0);
    // calloc: the pages are mapped and zeroed as first touched, so the budget is not committed up
    // front; 4 floats of slack for the 4-wide loads of the last voxel.
    m.storage.reset(static_cast<float*>(std::calloc(m.rows * m.frame_floats + 4, sizeof(float))));
    if (!m.storage)
        throw Error("sampler: cannot allocate a cache of " + std::to_string(m.rows) + " frames (" +
                    std::to_string(m.rows * m.frame_floats * sizeof(float)) + " bytes)");
}

Sampler::~Sampler() = default;
Sampler::Sampler(Sampler&&) noexcept = default;
Sampler& Sampler::operator=(Sampler&&) noexcept = default;

glm::vec3 Sampler::sample(double t, const glm::dvec3& p) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
        throw Error("sampler: point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
                    ") is not finite");
    float out[3];
    impl_->sample_point(impl_->time_sample(t), p.x, p.y, p.z, out);
    return {out[0], out[1], out[2]};
}

void Sampler::sample_batch(double t, const float* xyz, std::size_t count, float* out) {
    if (count > 0 && (xyz == nullptr || out == nullptr)) throw Error("sampler: null points or output with count > 0");
    Impl& m = *impl_;
    const TimeSample ts = m.time_sample(t);
    // Points are usually scattered over the domain (an emitter's particles are stored in emission
    // order, not in space): start the loads of point i + ahead while point i is computed.
    constexpr std::size_t ahead = 8;
    for (std::size_t i = 0; i < count; ++i) {
        if (i + ahead < count) m.prefetch_point(xyz + 3 * (i + ahead), ts);
        const float* p = xyz + 3 * i;
        float* o = out + 3 * i;
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
            o[0] = o[1] = o[2] = std::numeric_limits<float>::quiet_NaN();
            continue;
        }
        m.sample_point(ts, p[0], p[1], p[2], o);
    }
}

void Sampler::decode_frame(int k, float* out) {
    Impl& m = *impl_;
    if (k < 0 || k >= m.frame_count)
        throw Error("sampler decode_frame: frame " + std::to_string(k) + " out of range [0, " +
                    std::to_string(m.frame_count) + ")");
    if (out == nullptr) throw Error("sampler decode_frame: null output buffer");
    const std::size_t row = std::size_t(m.row_of[std::size_t(k)]);
    for (std::size_t b = 0; b < m.brick_count; ++b)
        if (m.tags[row * m.brick_count + b] != k + 1) m.fill(b, k, k);
    std::memcpy(out, m.row_data(row), m.frame_floats * sizeof(float));
}

const Field& Sampler::field() const { return *impl_->field; }
const std::shared_ptr<const Field>& Sampler::field_ptr() const { return impl_->field; }
Border Sampler::border() const { return impl_->border; }
std::size_t Sampler::cache_capacity_units() const { return impl_->rows * impl_->brick_count; }
std::size_t Sampler::cache_bytes() const { return impl_->rows * impl_->frame_floats * sizeof(float); }
std::uint64_t Sampler::unit_decodes() const { return impl_->decodes; }

}  // namespace loopfield
