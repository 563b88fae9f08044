// loopfield — sampling a Field: velocity(t, p) through a small cache of decoded units.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/field.hpp"

namespace loopfield {

/// Outside the domain box [origin, origin + dims * h]:
enum class Border {
    clamp,  ///< the value at the nearest point of the voxel-centre box (u clamped to [0, n-1]).
    zero,   ///< zero velocity. Inside the box the two modes agree.
};

struct SamplerOptions {
    Border border = Border::clamp;
    /// Memory for decoded frames (float32, the grid's voxels x 3 each, filled brick by brick
    /// as used; pages are committed as first touched). The cache keeps as many frames as fit,
    /// but never fewer than 2 (whatever the budget), and with room for two frame groups it
    /// keeps whole groups (a unit then decodes straight into place). The default 64 MiB keeps
    /// 16 frames of a 50 x 50 x 100 grid (two groups of 8: playing forward decodes each unit
    /// once per group), 12 of a 64 x 64 x 112 grid, and 2 of a 128 x 128 x 160 grid.
    std::size_t cache_bytes = std::size_t(64) << 20;
};

/// Samples a Field with a small cache of decoded units. Cheap to create; NOT
/// thread-safe: use one Sampler per thread (many Samplers may share one Field).
/// After warm-up, sample and sample_batch do not allocate.
class Sampler {
public:
    /// Throws Error on a null field.
    explicit Sampler(std::shared_ptr<const Field> field, const SamplerOptions& options = {});
    ~Sampler();
    Sampler(Sampler&&) noexcept;
    Sampler& operator=(Sampler&&) noexcept;

    /// Velocity at time t (frames; any finite real) and world point p. Throws Error on a
    /// non-finite t or p.
    glm::vec3 sample(double t, const glm::dvec3& p);
    /// `count` points xyz[3 i .. 3 i + 2] (world) at one time t, into out[3 i .. 3 i + 2].
    /// Caller-owned arrays; a non-finite point gives NaN output (no throw per point).
    /// Throws Error on a non-finite t, or a null pointer with count > 0.
    void sample_batch(double t, const float* xyz, std::size_t count, float* out);

    /// Frame k in [0, K) into `out` (3 * voxel_count floats, x fastest), like
    /// Field::decode_frame, but through this Sampler's unit cache: playing frames in
    /// order decodes each unit once per frame group instead of once per frame, when the
    /// cache holds a group's bricks (see SamplerOptions). Throws Error on a bad k or null out.
    void decode_frame(int k, float* out);

    const Field& field() const;
    const std::shared_ptr<const Field>& field_ptr() const;
    Border border() const;
    std::size_t cache_capacity_units() const;  ///< brick frames (one brick, one frame) the cache holds.
    std::size_t cache_bytes() const;           ///< memory the cache holds when full.
    std::uint64_t unit_decodes() const;        ///< units decoded so far (cache misses).

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

/// A Sampler is single-threaded and keeps a cache, so each sampling call leases one from
/// the pool (making one if none is idle) and gives it back: every thread sampling at the
/// same moment has its own cache, and caches stay warm from call to call.
class SamplerPool {
public:
    SamplerPool(std::shared_ptr<const Field> field, const SamplerOptions& options);

    const std::shared_ptr<const Field>& field() const { return field_; }
    const SamplerOptions& options() const { return options_; }

    class Lease {
    public:
        explicit Lease(SamplerPool& pool);
        ~Lease();
        Lease(const Lease&) = delete;
        Lease& operator=(const Lease&) = delete;
        Sampler* operator->() { return sampler_.get(); }
        Sampler& operator*() { return *sampler_; }

    private:
        SamplerPool& pool_;
        std::unique_ptr<Sampler> sampler_;
    };

private:
    std::shared_ptr<const Field> field_;
    SamplerOptions options_;
    std::mutex mutex_;
    std::vector<std::unique_ptr<Sampler>> idle_;
};

}  // namespace loopfield
