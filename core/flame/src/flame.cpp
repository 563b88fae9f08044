// The flame's transport: heat and smoke carried by the frames' velocity.
#include "loopfield/flame.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "loopfield/error.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void require(bool ok, const std::string& what) {
    if (!ok) throw Error("flame: " + what);
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Trilinear lookups at continuous voxel indices (voxel centres at integers), x fastest.
struct Lookup {
    glm::ivec3 dims;
    std::size_t sx = 1, sy = 1;

    explicit Lookup(const glm::ivec3& d) : dims(d), sx(std::size_t(d.x)), sy(std::size_t(d.x) * std::size_t(d.y)) {}

    // The cell and weights of u, clamped into the grid (values beyond the last centre are the edge's).
    struct Cell {
        std::size_t base;
        std::size_t dx, dy, dz;  // offsets to the +1 neighbours (0 on a one-voxel axis)
        float fx, fy, fz;
    };
    static void axis(float u, int n, int& i, float& f) {
        u = std::min(std::max(u, 0.0f), float(n - 1));
        i = std::min(int(u), std::max(n - 2, 0));
        f = n > 1 ? u - float(i) : 0.0f;
    }
    Cell cell(const glm::vec3& u) const {
        int i, j, k;
        Cell c;
        axis(u.x, dims.x, i, c.fx);
        axis(u.y, dims.y, j, c.fy);
        axis(u.z, dims.z, k, c.fz);
        c.base = std::size_t(i) + sx * std::size_t(j) + sy * std::size_t(k);
        c.dx = dims.x > 1 ? 1 : 0;
        c.dy = dims.y > 1 ? sx : 0;
        c.dz = dims.z > 1 ? sy : 0;
        return c;
    }
    template <class T>
    static T at(const T* f, const Cell& c) {
        const T* p = f + c.base;
        const T c00 = p[0] + c.fx * (p[c.dx] - p[0]);
        const T c10 = p[c.dy] + c.fx * (p[c.dy + c.dx] - p[c.dy]);
        const T c01 = p[c.dz] + c.fx * (p[c.dz + c.dx] - p[c.dz]);
        const T c11 = p[c.dz + c.dy] + c.fx * (p[c.dz + c.dy + c.dx] - p[c.dz + c.dy]);
        const T c0 = c00 + c.fy * (c10 - c00);
        const T c1 = c01 + c.fy * (c11 - c01);
        return c0 + c.fz * (c1 - c0);
    }
    // Whether u lies in the grid's box (half a voxel beyond the outer centres): outside it is ambient air.
    bool inside(const glm::vec3& u) const {
        return u.x >= -0.5f && u.y >= -0.5f && u.z >= -0.5f && u.x <= float(dims.x) - 0.5f &&
               u.y <= float(dims.y) - 0.5f && u.z <= float(dims.z) - 0.5f;
    }
};

double top_speed(const Frame& f) {
    double top = 0.0;
    for (const glm::vec3& v : f) top = std::max(top, glm::dot(glm::dvec3(v), glm::dvec3(v)));
    return std::sqrt(top);
}

}  // namespace

int flame_substeps(FrameSource& velocity, const FlameOptions& options) {
    options.validate();
    if (options.substeps > 0) return options.substeps;
    const std::shared_ptr<const Frame> first = velocity.load(0);
    if (!first || first->size() != velocity.grid().voxel_count())
        throw Error("flame: velocity frame 0 does not hold " + std::to_string(velocity.grid().voxel_count()) + " voxels");
    const double voxels = 1.5 * top_speed(*first) / velocity.fps() / velocity.grid().voxel_size;
    if (!std::isfinite(voxels)) throw Error("flame: velocity frame 0's top speed is not finite in voxels a frame");
    return int(std::clamp(std::ceil(voxels / options.max_cfl), 1.0, 64.0));
}

void FlameEmitter::validate() const {
    require(finite(centre), "the emitter's centre (" + number(centre.x) + ", " + number(centre.y) + ", " +
                                number(centre.z) + ") is not finite");
    require(std::isfinite(radius) && radius > 0.0, "the emitter's radius is " + number(radius) + ", must be > 0");
    require(std::isfinite(height) && height >= 0.0, "the emitter's height is " + number(height) + ", must be >= 0");
}

void FlameOptions::validate() const {
    emitter.validate();
    auto positive = [](double v, const char* name) {
        require(std::isfinite(v) && v > 0.0, std::string(name) + " is " + number(v) + ", must be > 0");
    };
    auto non_negative = [](double v, const char* name) {
        require(std::isfinite(v) && v >= 0.0, std::string(name) + " is " + number(v) + ", must be >= 0");
    };
    // Bounded so that the emission table's steps and the picture's light stay finite floats.
    require(std::isfinite(temperature) && temperature >= 1e-6 && temperature <= 1e6,
            "temperature is " + number(temperature) + ", must be 1e-6 to 1e6");
    require(std::isfinite(smoke) && smoke >= 0.0 && smoke <= 1e6, "smoke is " + number(smoke) + ", must be 0 to 1e6");
    non_negative(cooling, "cooling");
    non_negative(smoke_fade, "smoke_fade");
    positive(max_cfl, "max_cfl");
    positive(exposure, "exposure");
    non_negative(smoke_opacity, "smoke_opacity");
    non_negative(ambient, "ambient");
    require(axis >= 0 && axis <= 2, "axis is " + std::to_string(axis) + ", must be 0 (x), 1 (y) or 2 (z)");
    require(min_height >= 1 && min_height <= 8192, "min_height is " + std::to_string(min_height) + ", must be 1 to 8192");
    require(substeps >= 0 && substeps <= 64, "substeps is " + std::to_string(substeps) + ", must be 0 (from the speed) to 64");
    require(threads >= 0, "threads is " + std::to_string(threads) + ", must be >= 0");
}

struct Flame::Impl {
    FrameSource& source;
    bool periodic;
    FlameOptions options;
    Grid grid;
    Lookup lookup;
    int frame = 0;
    int substeps = 1;
    std::shared_ptr<const Frame> now, next;  // velocity frames `frame` and `frame + 1`
    std::vector<float> temperature, smoke, temperature_out, smoke_out;
    Frame velocity;                                  // the substep's velocity, between now and next
    std::vector<std::pair<std::size_t, float>> emitter;  // voxels the emitter reaches and its weight there
    detail::ThreadPool pool;

    Impl(FrameSource& s, bool p, const FlameOptions& o)
        : source(s), periodic(p), options(o), grid(s.grid()), lookup(s.grid().dims), pool(o.threads) {
        options.validate();
        grid.validate();
        require(source.frame_count() >= 2, "the velocity has " + std::to_string(source.frame_count()) +
                                                " frame(s); a flame needs at least 2");
        require(std::isfinite(source.fps()) && source.fps() > 0.0, "the velocity's frame rate is " + number(source.fps()));
        const std::size_t n = grid.voxel_count();
        temperature.assign(n, 0.0f);
        smoke.assign(n, 0.0f);
        temperature_out.assign(n, 0.0f);
        smoke_out.assign(n, 0.0f);
        velocity.resize(n);
        place_emitter();
        require(!emitter.empty(), "the emitter (centre (" + number(o.emitter.centre.x) + ", " +
                                      number(o.emitter.centre.y) + ", " + number(o.emitter.centre.z) + "), radius " +
                                      number(o.emitter.radius) + ") holds no voxel centre of " + describe(grid));
        now = load(0);
        check_finite(*now, 0);
        substeps = flame_substeps(source, options);
        bricks = (grid.dims + (kBrick - 1)) / kBrick;
        slice_marks.assign(std::size_t(bricks.x * bricks.y) * std::size_t(grid.dims.z), 0);
        traced_now.resize(std::size_t(grid.dims.z));
        traced_before.resize(std::size_t(grid.dims.z));
        emitter_box = {glm::ivec3(grid.dims), glm::ivec3(0)};
        for (const auto& [i, w] : emitter) {
            const glm::ivec3 v(int(i % std::size_t(grid.dims.x)), int(i / std::size_t(grid.dims.x) % std::size_t(grid.dims.y)),
                               int(i / (std::size_t(grid.dims.x) * std::size_t(grid.dims.y))));
            emitter_box.lo = glm::min(emitter_box.lo, v);
            emitter_box.hi = glm::max(emitter_box.hi, v + 1);
        }
        active = Box{};
    }

    std::shared_ptr<const Frame> load(int t) {
        const int index = periodic ? t % source.frame_count() : t;
        std::shared_ptr<const Frame> f = source.load(index);
        if (!f || f->size() != grid.voxel_count())
            throw Error("flame: velocity frame " + std::to_string(index) + " does not hold " +
                        std::to_string(grid.voxel_count()) + " voxels");
        return f;
    }

    void place_emitter() {
        const FlameEmitter& e = options.emitter;
        for (int z = 0; z < grid.dims.z; ++z)
            for (int y = 0; y < grid.dims.y; ++y)
                for (int x = 0; x < grid.dims.x; ++x) {
                    const glm::dvec3 d = grid.voxel_center(x, y, z) - e.centre;
                    double q2;
                    if (e.height > 0.0) {
                        const double radial = (d.x * d.x + d.y * d.y) / (e.radius * e.radius);
                        const double vertical = 2.0 * d.z / e.height;
                        q2 = std::max(radial, vertical * vertical);
                    } else {
                        q2 = glm::dot(d, d) / (e.radius * e.radius);
                    }
                    if (q2 < 1.0) emitter.emplace_back(grid.index(x, y, z), float((1.0 - q2) * (1.0 - q2)));
                }
    }

    // The box of voxels [lo, hi) outside which temperature and smoke are 0.
    struct Box {
        glm::ivec3 lo{0}, hi{0};
        bool empty() const { return !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z); }
    };
    Box active;          // of `temperature` and `smoke`
    Box emitter_box;
    // Per z slice, the boxes of the voxels a substep traced to nonzero values: in the current values
    // (`temperature`, `smoke`) and in the buffers the next substep writes (the values before them).
    std::vector<Box> traced_now, traced_before;

    // Heat and smoke by brick of kBrick^3 voxels: per z slice, the bricks (x, y) whose voxels in that
    // slice hold some (each slice written by the thread that traces it).
    static constexpr int kBrick = 4;
    glm::ivec3 bricks{1};
    std::vector<std::uint8_t> slice_marks;

    // The bricks within `reach` voxels (and the interpolation's cell) of a brick that holds heat or
    // smoke: a voxel outside them traces back to zeros only.
    std::vector<std::uint8_t> reachable_bricks(int reach) const {
        const std::size_t layer = std::size_t(bricks.x * bricks.y);
        std::vector<std::uint8_t> held(layer * std::size_t(bricks.z), 0);
        for (int z = 0; z < grid.dims.z; ++z)
            for (std::size_t b = 0; b < layer; ++b)
                held[std::size_t(z / kBrick) * layer + b] |= slice_marks[std::size_t(z) * layer + b];
        const int r = (reach + 1) / kBrick + 1;
        // A separable max over [-r, r] bricks along each axis.
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<std::uint8_t> out(held.size(), 0);
            for (int z = 0; z < bricks.z; ++z)
                for (int y = 0; y < bricks.y; ++y)
                    for (int x = 0; x < bricks.x; ++x) {
                        glm::ivec3 c(x, y, z);
                        const int lo = std::max(c[axis] - r, 0), hi = std::min(c[axis] + r, bricks[axis] - 1);
                        std::uint8_t any = 0;
                        for (int k = lo; k <= hi && !any; ++k) {
                            c[axis] = k;
                            any = held[std::size_t(c.z) * layer + std::size_t(c.y * bricks.x + c.x)];
                        }
                        out[std::size_t(z) * layer + std::size_t(y * bricks.x + x)] = any;
                    }
            held.swap(out);
        }
        return held;
    }

    // Values below this share of the emitter's are dropped to 0: far below what a picture shows, and
    // the heat and smoke then stay in a box the substeps need not look beyond.
    static constexpr float kNegligible = 1e-4f;

    static Box grown(Box b, int cells, const glm::ivec3& dims) {
        if (b.empty()) return b;
        b.lo = glm::max(b.lo - cells, glm::ivec3(0));
        b.hi = glm::min(b.hi + cells, dims);
        return b;
    }
    static Box united(const Box& a, const Box& b) {
        if (a.empty()) return b;
        if (b.empty()) return a;
        return {glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)};
    }

    // One substep of `seconds` at the velocity `velocity` (top speed `top`): back-trace, decay, inject.
    // Only voxels that a back-trace can bring heat or smoke to are traced: the active box grown by the
    // substep's largest displacement and the interpolation's cell; every other voxel is 0.
    void substep(double seconds, double top) {
        const float cells = float(seconds / grid.voxel_size);  // index units per velocity unit
        const float cool = float(std::exp(-options.cooling * seconds));
        const float fade = float(std::exp(-options.smoke_fade * seconds));
        const float t_floor = kNegligible * float(options.temperature), s_floor = kNegligible * float(options.smoke);
        const glm::vec3* v = velocity.data();
        const int reach = int(std::min(std::ceil(double(top) * cells), double(glm::max(grid.dims.x, glm::max(grid.dims.y, grid.dims.z)))));
        const Box region = united(grown(active, reach + 2, grid.dims), emitter_box);
        // The output buffers still hold the values before the current ones: clear them.
        for (int z = 0; z < grid.dims.z; ++z) {
            const Box& old = traced_before[std::size_t(z)];
            if (old.empty()) continue;
            for (int y = old.lo.y; y < old.hi.y; ++y) {
                const std::size_t row = grid.index(0, y, z);
                std::fill(temperature_out.begin() + std::ptrdiff_t(row + std::size_t(old.lo.x)),
                          temperature_out.begin() + std::ptrdiff_t(row + std::size_t(old.hi.x)), 0.0f);
                std::fill(smoke_out.begin() + std::ptrdiff_t(row + std::size_t(old.lo.x)),
                          smoke_out.begin() + std::ptrdiff_t(row + std::size_t(old.hi.x)), 0.0f);
            }
        }
        for (int z = 0; z < grid.dims.z; ++z)  // slices outside the region hold nothing
            if (z < region.lo.z || z >= region.hi.z)
                std::fill(slice_marks.begin() + std::ptrdiff_t(std::size_t(z) * std::size_t(bricks.x * bricks.y)),
                          slice_marks.begin() + std::ptrdiff_t(std::size_t(z + 1) * std::size_t(bricks.x * bricks.y)), std::uint8_t(0));
        // Bricks whose voxels a back-trace can bring heat or smoke to: those within reach of a brick
        // that holds some. Every other voxel of the region is 0 without tracing.
        const std::vector<std::uint8_t> traced = reachable_bricks(reach);
        std::vector<Box> written(std::size_t(grid.dims.z));
        pool.for_each(std::size_t(region.hi.z - region.lo.z), [&](std::size_t slice) {
            const int z = region.lo.z + int(slice);
            Box b{glm::ivec3(grid.dims), glm::ivec3(0)};
            std::uint8_t* marks = &slice_marks[std::size_t(z) * std::size_t(bricks.x * bricks.y)];
            std::fill(marks, marks + bricks.x * bricks.y, std::uint8_t(0));
            const std::uint8_t* traced_row = &traced[std::size_t(z / kBrick) * std::size_t(bricks.x * bricks.y)];
            for (int y = region.lo.y; y < region.hi.y; ++y)
                for (int x = region.lo.x; x < region.hi.x; ++x) {
                    const std::size_t i = grid.index(x, y, z);
                    const std::size_t brick = std::size_t(x / kBrick + bricks.x * (y / kBrick));
                    float t = 0.0f, sm = 0.0f;
                    if (traced_row[brick]) {
                        const glm::vec3 p{float(x), float(y), float(z)};
                        const glm::vec3 mid = p - 0.5f * cells * v[i];
                        const glm::vec3 from = p - cells * Lookup::at(v, lookup.cell(mid));
                        if (lookup.inside(from)) {
                            const Lookup::Cell c = lookup.cell(from);
                            t = Lookup::at(temperature.data(), c) * cool;
                            sm = Lookup::at(smoke.data(), c) * fade;
                        }
                        if (t < t_floor) t = 0.0f;
                        if (sm < s_floor) sm = 0.0f;
                    }
                    temperature_out[i] = t;
                    smoke_out[i] = sm;
                    if (t > 0.0f || sm > 0.0f) {
                        b.lo = glm::min(b.lo, glm::ivec3(x, y, z));
                        b.hi = glm::max(b.hi, glm::ivec3(x + 1, y + 1, z + 1));
                        marks[brick] = 1;
                    }
                }
            written[std::size_t(z)] = b;
        });
        const float t0 = float(options.temperature), s0 = float(options.smoke);
        for (const auto& [i, w] : emitter) {
            temperature_out[i] = std::max(temperature_out[i], t0 * w);
            smoke_out[i] = std::max(smoke_out[i], s0 * w);
            const std::size_t x = i % std::size_t(grid.dims.x), y = i / std::size_t(grid.dims.x) % std::size_t(grid.dims.y),
                              z = i / (std::size_t(grid.dims.x) * std::size_t(grid.dims.y));
            slice_marks[z * std::size_t(bricks.x * bricks.y) + x / kBrick + std::size_t(bricks.x) * (y / kBrick)] = 1;
        }
        active = emitter_box;
        for (const Box& b : written) active = united(active, b);
        traced_before = std::move(traced_now);
        traced_now = std::move(written);
        temperature.swap(temperature_out);
        smoke.swap(smoke_out);
    }

    void check_finite(const Frame& f, int index) const {
        for (const glm::vec3& u : f)
            if (!std::isfinite(u.x) || !std::isfinite(u.y) || !std::isfinite(u.z))
                throw Error("flame: velocity frame " + std::to_string(index) + " holds a value that is not finite");
    }

    void advance() {
        if (!periodic && frame + 1 >= source.frame_count())
            throw Error("flame: the velocity has " + std::to_string(source.frame_count()) + " frames; frame " +
                        std::to_string(frame) + " is its last");
        next = load(frame + 1);
        const Frame& a = *now;
        const Frame& b = *next;
        check_finite(b, (frame + 1) % source.frame_count());
        const double seconds = 1.0 / source.fps();
        for (int s = 0; s < substeps; ++s) {
            const float w = float((s + 0.5) / substeps);
            std::vector<double> tops(std::size_t(pool.threads()), 0.0);
            std::atomic<std::size_t> chunk{0};
            pool.for_chunks(velocity.size(), [&](std::size_t begin, std::size_t end) {
                double top = 0.0;
                for (std::size_t i = begin; i < end; ++i) {
                    velocity[i] = a[i] + w * (b[i] - a[i]);
                    top = std::max(top, glm::dot(glm::dvec3(velocity[i]), glm::dvec3(velocity[i])));
                }
                tops[chunk++] = top;
            });
            substep(seconds / substeps, std::sqrt(*std::max_element(tops.begin(), tops.end())));
        }
        now = std::move(next);
        ++frame;
    }
};

Flame::Flame(FrameSource& velocity, bool periodic, const FlameOptions& options)
    : impl_(std::make_unique<Impl>(velocity, periodic, options)) {}
Flame::~Flame() = default;

const Grid& Flame::grid() const { return impl_->grid; }
int Flame::frame() const { return impl_->frame; }
bool Flame::can_advance() const { return impl_->periodic || impl_->frame + 1 < impl_->source.frame_count(); }
void Flame::advance() { impl_->advance(); }
const std::vector<float>& Flame::temperature() const { return impl_->temperature; }
const std::vector<float>& Flame::smoke() const { return impl_->smoke; }
std::pair<glm::ivec3, glm::ivec3> Flame::active_box() const { return {impl_->active.lo, impl_->active.hi}; }
const FlameOptions& Flame::options() const { return impl_->options; }

}  // namespace loopfield
