// The .lfld asset from memory: validate, open (copy and borrow), read every figure, sample a
// few points through a Sampler, decode every frame (float and half), verify every unit.
//
// Decoding is bounded by the harness, not by the reader: a few bytes of constant units may
// legitimately stand for a huge field (that is compression, not a bug), so frames are decoded
// only while the decoded floats stay under a budget.
#include <cmath>
#include <cstdint>
#include <vector>

#include "fuzz_common.hpp"
#include "lfld_mutator.hpp"
#include "loopfield/asset.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"

namespace {

using namespace loopfield;

constexpr std::size_t kMaxFrameVoxels = std::size_t(1) << 20;     // one dense frame: 12 MiB
constexpr std::size_t kMaxDecodedVoxels = std::size_t(1) << 22;   // over all frames decoded

void exercise(const std::shared_ptr<const Field>& field) {
    const Field& f = *field;
    // Every figure a tool prints: none may trap (UBSan) on any header value that was accepted.
    const Grid& g = f.grid();
    volatile double sink = f.fps() + f.duration_seconds() + f.tolerance() + f.max_speed() + f.max_rel_error() +
                           f.rms_rel_error() + f.compression_ratio() + g.bounds_max().x + f.bounds_min().y;
    (void)sink;
    (void)codec_name(f.codec());
    (void)f.brick(), (void)f.frames_per_group(), (void)f.format_version(), (void)f.brick_counts();
    (void)f.group_count(), (void)f.unit_count(), (void)f.unit_counts(), (void)f.provenance_json();
    (void)f.byte_size(), (void)f.dense_bytes(), (void)f.data();
    for (int gr = 0; gr < f.group_count() && gr < 4; ++gr) (void)f.frames_in_group(gr);

    const std::size_t voxels = g.voxel_count();
    const int K = f.frame_count();
    if (voxels > kMaxFrameVoxels) return;
    std::vector<float> frame(3 * voxels);
    std::vector<std::uint16_t> half(3 * voxels);

    // Every frame while within budget; past it, the first and the last.
    const std::size_t frames_in_budget = kMaxDecodedVoxels / voxels;
    for (int k = 0; k < K; ++k) {
        if (std::size_t(k) >= frames_in_budget && k != K - 1) continue;
        try {
            f.decode_frame(k, frame.data());
        } catch (const Error&) {
        }
    }
    try {
        f.decode_frame_half(0, half.data());
    } catch (const Error&) {
    }
    // A player, in order and back: what it keeps from one frame serves the next, also after a
    // frame that failed.
    {
        FramePlayer player(field);
        for (int k : {0, 1, 2, 3, 1, K - 1, 0}) {
            if (k < 0 || k >= K || std::size_t(k) >= frames_in_budget) continue;
            try {
                player.decode_frame(k, frame.data());
            } catch (const Error&) {
            }
        }
    }
    try {
        f.decode_frame(K, frame.data());  // out of range: must be refused
        fuzz::bug("decode_frame(K) did not throw");
    } catch (const Error&) {
    }

    // A Sampler with a small cache (it keeps at least two frames: bounded by kMaxFrameVoxels).
    SamplerOptions so;
    so.cache_bytes = std::size_t(1) << 20;
    const glm::dvec3 lo = f.bounds_min(), hi = f.bounds_max();
    const double lo3[3] = {lo.x, lo.y, lo.z}, hi3[3] = {hi.x, hi.y, hi.z};
    const bool sampler_ok = fuzz::sampler_clear_of_known_nan(lo3, hi3, g.voxel_size);
    for (Border border : {Border::clamp, Border::zero}) {
        if (!sampler_ok) break;
        so.border = border;
        try {
            Sampler s(std::shared_ptr<const Field>(&f, [](const Field*) {}), so);
            const double fr[] = {-0.25, 0.0, 0.13, 0.5, 0.77, 1.0, 1.5};
            const double ts[] = {0.0, 0.5, double(K) - 0.5, -1.25, 1e9, -1e12};
            std::vector<float> xyz;
            for (double t : ts)
                for (int i = 0; i < 7; ++i) {
                    const glm::dvec3 p = lo + (hi - lo) * glm::dvec3(fr[i], fr[(i + 2) % 7], fr[(i + 5) % 7]);
                    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
                    (void)s.sample(t, p);
                    xyz.insert(xyz.end(), {float(p.x), float(p.y), float(p.z)});
                }
            // A non-finite point gives NaN (field.hpp); at least 8 points before it, so that the
            // batch's look-ahead (prefetch) meets it too.
            if (!fuzz::skip("sampler-nan")) xyz.insert(xyz.end(), {NAN, 0.0f, INFINITY});
            std::vector<float> out(xyz.size());
            s.sample_batch(0.25, xyz.data(), xyz.size() / 3, out.data());
            if (K <= 32 && std::size_t(K) * voxels <= kMaxDecodedVoxels)
                for (int k = 0; k < K; ++k) s.decode_frame(k, frame.data());
        } catch (const Error&) {
        }
    }

    if (std::size_t(K) * voxels <= kMaxDecodedVoxels) {
        try {
            f.verify();
        } catch (const Error&) {
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (!fuzz::lfld_clear_of_layout_overflow(data, size)) return 0;
    bool valid_with_units = false;
    try {
        (void)asset::validate(data, size, true, "fuzz");
        valid_with_units = true;
    } catch (const Error&) {
    }
    std::shared_ptr<const Field> field;
    try {
        field = Field::from_memory(data, size, BufferMode::copy);
    } catch (const Error&) {
        if (valid_with_units) fuzz::bug("asset::validate accepted an image that Field::from_memory refused");
        return 0;
    }
    exercise(field);
    field.reset();

    // Borrowed in place: the same image opens the same way.
    try {
        field = Field::from_memory(data, size, BufferMode::borrow);
    } catch (const Error&) {
        fuzz::bug("Field::from_memory accepted a copy but refused the same bytes borrowed");
    }
    const Grid& g = field->grid();
    if (g.voxel_count() <= kMaxFrameVoxels) {
        std::vector<float> frame(3 * g.voxel_count());
        try {
            field->decode_frame(field->frame_count() - 1, frame.data());
        } catch (const Error&) {
        }
    }
    return 0;
}
