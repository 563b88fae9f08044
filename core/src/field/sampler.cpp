// The Sampler: trilinear in space, linear in time, over a cache of decoded brick
// frames (float32, full brick stride). The cache is a table of `rows` x bricks:
// frame k of brick b lives in row k mod rows, column b. Frames k and k + 1 are always in
// different rows, so the two frames a sample blends never evict each other, and time
// moving forward overwrites the oldest frames. A miss decodes the brick's whole unit
// once and stores the requested frame and the next ones of its group (up to rows - 1).
#include <cmath>
#include <cstring>
#include <limits>

#include "field_impl.hpp"
#include "loopfield/error.hpp"

namespace loopfield {

namespace {

struct TimeSample {
    int frame0, frame1;        // frames blended, in [0, K)
    std::size_t row0, row1;    // their cache rows, times the brick count
    float weight;              // of the later frame
};

inline glm::vec3 lerp3(const glm::vec3& a, const glm::vec3& b, float w) { return a + (b - a) * w; }

inline glm::vec3 load(const float* p) { return {p[0], p[1], p[2]}; }

}  // namespace

struct Sampler::Impl {
    std::shared_ptr<const Field> field;
    Border border = Border::clamp;
    glm::ivec3 dims;
    glm::dvec3 origin, bounds_max;
    double inv_h = 1.0;
    int frame_count = 1, frames_per_group = 1, brick = 16, brick_shift = 4;
    glm::ivec3 bricks;
    std::size_t brick_count = 1;
    std::size_t frame_floats = 0;           // one brick frame
    std::size_t rows = 2;                   // frames cached per brick
    struct Slot {
        std::int64_t tag = 0;  // frame + 1 held; 0 = empty
        float* data = nullptr;
    };
    std::vector<Slot> table;                     // rows x bricks
    std::vector<std::unique_ptr<float[]>> storage;  // owns each slot's data
    std::vector<float> unit_scratch;        // one decoded unit, while filling
    std::uint64_t decodes = 0;

    /// Brick b's frame k, whose cache row (times the brick count) is `row`.
    const float* frame(std::size_t b, int k, std::size_t row) {
        const Slot& slot = table[row + b];
        if (slot.tag == k + 1) return slot.data;
        return fill(b, k);
    }
    const float* fill(std::size_t b, int k) {
        const int group = k / frames_per_group, first = group * frames_per_group;
        const int frames = std::min(frames_per_group, frame_count - first);
        unit_scratch.resize(frame_floats * std::size_t(frames_per_group));
        field->decode_unit(b, group, unit_scratch.data());
        ++decodes;
        // Frame k and the next ones of its group, never more than rows - 1 (so k's row survives).
        const int last = std::min(first + frames - 1, k + int(rows) - 2);
        for (int f = k; f <= std::max(k, last); ++f) {
            const std::size_t s = (std::size_t(f) % rows) * brick_count + b;
            if (!storage[s]) {
                storage[s].reset(new float[frame_floats]);
                table[s].data = storage[s].get();
            }
            std::memcpy(table[s].data, unit_scratch.data() + std::size_t(f - first) * frame_floats,
                        frame_floats * sizeof(float));
            table[s].tag = f + 1;
        }
        return table[(std::size_t(k) % rows) * brick_count + b].data;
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
        return {f0, f1, (std::size_t(f0) % rows) * brick_count, (std::size_t(f1) % rows) * brick_count,
                float(tau - double(f0))};
    }

    /// Continuous index on one axis, clamped to the voxel-centre range: base voxel, next voxel, fraction.
    static inline void axis(double u, int n, int& i0, int& i1, float& f) {
        u = u < 0.0 ? 0.0 : u;
        const double top = double(n - 1);
        u = u > top ? top : u;
        i0 = int(u);
        if (i0 > n - 2) i0 = n > 1 ? n - 2 : 0;
        i1 = n > 1 ? i0 + 1 : 0;
        f = float(u - double(i0));
    }

    glm::vec3 sample_point(const TimeSample& ts, double px, double py, double pz) {
        if (border == Border::zero &&
            !(px >= origin.x && px <= bounds_max.x && py >= origin.y && py <= bounds_max.y && pz >= origin.z &&
              pz <= bounds_max.z))
            return glm::vec3(0.0f);
        int x0, x1, y0, y1, z0, z1;
        float fx, fy, fz;
        axis((px - origin.x) * inv_h - 0.5, dims.x, x0, x1, fx);
        axis((py - origin.y) * inv_h - 0.5, dims.y, y0, y1, fy);
        axis((pz - origin.z) * inv_h - 0.5, dims.z, z0, z1, fz);
        const int mask = brick - 1;
        const int lx = x0 & mask, ly = y0 & mask, lz = z0 & mask;
        glm::vec3 v[2];
        if (lx + (x1 - x0) <= mask && ly + (y1 - y0) <= mask && lz + (z1 - z0) <= mask) {
            // The whole stencil lies in one brick.
            const std::size_t b = std::size_t(x0 >> brick_shift) +
                                  std::size_t(bricks.x) * (std::size_t(y0 >> brick_shift) +
                                                           std::size_t(bricks.y) * std::size_t(z0 >> brick_shift));
            const std::size_t local = 3 * (std::size_t(lx) + std::size_t(brick) * (std::size_t(ly) + std::size_t(brick) * std::size_t(lz)));
            const std::size_t dx = 3 * std::size_t(x1 - x0), dy = 3 * std::size_t(brick) * std::size_t(y1 - y0),
                              dz = 3 * std::size_t(brick) * std::size_t(brick) * std::size_t(z1 - z0);
            for (int k = 0; k < 2; ++k) {
                const float* p = frame(b, k ? ts.frame1 : ts.frame0, k ? ts.row1 : ts.row0) + local;
                const glm::vec3 c00 = lerp3(load(p), load(p + dx), fx);
                const glm::vec3 c10 = lerp3(load(p + dy), load(p + dy + dx), fx);
                const glm::vec3 c01 = lerp3(load(p + dz), load(p + dz + dx), fx);
                const glm::vec3 c11 = lerp3(load(p + dz + dy), load(p + dz + dy + dx), fx);
                v[k] = lerp3(lerp3(c00, c10, fy), lerp3(c01, c11, fy), fz);
            }
        } else {
            // The stencil straddles bricks (usually two): look each distinct brick up once.
            const int bx[2] = {x0 >> brick_shift, x1 >> brick_shift}, by[2] = {y0 >> brick_shift, y1 >> brick_shift},
                      bz[2] = {z0 >> brick_shift, z1 >> brick_shift};
            const int sx = bx[0] != bx[1], sy = by[0] != by[1], sz = bz[0] != bz[1];
            const int xs[2] = {x0 & mask, x1 & mask}, ys[2] = {y0 & mask, y1 & mask}, zs[2] = {z0 & mask, z1 & mask};
            for (int k = 0; k < 2; ++k) {
                const int f = k ? ts.frame1 : ts.frame0;
                const std::size_t row = k ? ts.row1 : ts.row0;
                const float* bricks_data[8];
                for (int corner = 0; corner < 8; ++corner) {
                    const int cx = (corner & 1) & sx, cy = ((corner >> 1) & 1) & sy, cz = (corner >> 2) & sz;
                    const int key = cx | (cy << 1) | (cz << 2);
                    if (key != corner) {
                        bricks_data[corner] = bricks_data[key];
                        continue;
                    }
                    const std::size_t b = std::size_t(bx[cx]) +
                                          std::size_t(bricks.x) * (std::size_t(by[cy]) + std::size_t(bricks.y) * std::size_t(bz[cz]));
                    bricks_data[corner] = frame(b, f, row);
                }
                glm::vec3 c[8];
                for (int corner = 0; corner < 8; ++corner) {
                    const int ix = corner & 1, iy = (corner >> 1) & 1, iz = corner >> 2;
                    const std::size_t local =
                        3 * (std::size_t(xs[ix]) + std::size_t(brick) * (std::size_t(ys[iy]) + std::size_t(brick) * std::size_t(zs[iz])));
                    c[corner] = load(bricks_data[corner] + local);
                }
                v[k] = lerp3(lerp3(lerp3(c[0], c[1], fx), lerp3(c[2], c[3], fx), fy),
                             lerp3(lerp3(c[4], c[5], fx), lerp3(c[6], c[7], fx), fy), fz);
            }
        }
        return lerp3(v[0], v[1], ts.weight);
    }
};

Sampler::Sampler(std::shared_ptr<const Field> field, const SamplerOptions& options) : impl_(std::make_unique<Impl>()) {
    if (!field) throw Error("sampler: null field");
    if (options.border != Border::clamp && options.border != Border::zero)
        throw Error("sampler: unknown border mode " + std::to_string(int(options.border)));
    Impl& m = *impl_;
    m.field = std::move(field);
    m.border = options.border;
    const Grid& g = m.field->grid();
    m.dims = g.dims;
    m.origin = g.origin;
    m.bounds_max = g.bounds_max();
    m.inv_h = 1.0 / g.voxel_size;
    m.frame_count = m.field->frame_count();
    m.frames_per_group = m.field->frames_per_group();
    m.brick = m.field->brick();
    m.brick_shift = 0;
    while ((1 << m.brick_shift) < m.brick) ++m.brick_shift;
    m.bricks = m.field->brick_counts();
    m.brick_count = std::size_t(m.bricks.x) * std::size_t(m.bricks.y) * std::size_t(m.bricks.z);
    m.frame_floats = std::size_t(m.brick) * std::size_t(m.brick) * std::size_t(m.brick) * 3;
    // As many frames per brick as the budget allows, at least 2 (the two frames a sample blends).
    const std::size_t row_bytes = m.frame_floats * sizeof(float) * m.brick_count;
    m.rows = std::max<std::size_t>(2, std::min<std::size_t>(options.cache_bytes / row_bytes, std::size_t(m.frame_count) + 1));
    m.table.assign(m.rows * m.brick_count, Impl::Slot{});
    m.storage.resize(m.table.size());
}

Sampler::~Sampler() = default;
Sampler::Sampler(Sampler&&) noexcept = default;
Sampler& Sampler::operator=(Sampler&&) noexcept = default;

glm::vec3 Sampler::sample(double t, const glm::dvec3& p) {
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
        throw Error("sampler: point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) +
                    ") is not finite");
    return impl_->sample_point(impl_->time_sample(t), p.x, p.y, p.z);
}

void Sampler::sample_batch(double t, const float* xyz, std::size_t count, float* out) {
    if (count > 0 && (xyz == nullptr || out == nullptr)) throw Error("sampler: null points or output with count > 0");
    Impl& m = *impl_;
    const TimeSample ts = m.time_sample(t);
    for (std::size_t i = 0; i < count; ++i) {
        const float* p = xyz + 3 * i;
        float* o = out + 3 * i;
        if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) {
            o[0] = o[1] = o[2] = std::numeric_limits<float>::quiet_NaN();
            continue;
        }
        const glm::vec3 v = m.sample_point(ts, p[0], p[1], p[2]);
        o[0] = v.x, o[1] = v.y, o[2] = v.z;
    }
}

void Sampler::decode_frame(int k, float* out) {
    Impl& m = *impl_;
    if (k < 0 || k >= m.frame_count)
        throw Error("sampler decode_frame: frame " + std::to_string(k) + " out of range [0, " +
                    std::to_string(m.frame_count) + ")");
    if (out == nullptr) throw Error("sampler decode_frame: null output buffer");
    const std::size_t cache_row = (std::size_t(k) % m.rows) * m.brick_count;
    const std::size_t row = 3 * std::size_t(m.dims.x), slice = row * std::size_t(m.dims.y);
    const std::size_t b3 = std::size_t(m.brick);
    for (std::size_t b = 0; b < m.brick_count; ++b) {
        const float* unit = m.frame(b, k, cache_row);
        const int bx = int(b % std::size_t(m.bricks.x)) * m.brick;
        const int by = int((b / std::size_t(m.bricks.x)) % std::size_t(m.bricks.y)) * m.brick;
        const int bz = int(b / (std::size_t(m.bricks.x) * std::size_t(m.bricks.y))) * m.brick;
        const int nx = std::min(m.brick, m.dims.x - bx), ny = std::min(m.brick, m.dims.y - by),
                  nz = std::min(m.brick, m.dims.z - bz);
        float* base = out + 3 * std::size_t(bx) + row * std::size_t(by) + slice * std::size_t(bz);
        for (int z = 0; z < nz; ++z)
            for (int y = 0; y < ny; ++y)
                std::memcpy(base + slice * std::size_t(z) + row * std::size_t(y),
                            unit + 3 * b3 * (std::size_t(y) + b3 * std::size_t(z)), 3 * std::size_t(nx) * sizeof(float));
    }
}

const Field& Sampler::field() const { return *impl_->field; }
const std::shared_ptr<const Field>& Sampler::field_ptr() const { return impl_->field; }
Border Sampler::border() const { return impl_->border; }
std::size_t Sampler::cache_capacity_units() const { return impl_->table.size(); }
std::size_t Sampler::cache_bytes() const { return impl_->table.size() * impl_->frame_floats * sizeof(float); }
std::uint64_t Sampler::unit_decodes() const { return impl_->decodes; }

}  // namespace loopfield
