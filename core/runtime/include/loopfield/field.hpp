// loopfield — the compressed looped field (sampling: sampler.hpp; encoding: encoder.hpp).
//
// A Field is a baked loop of K frames held compressed per unit (codec.hpp): it
// is always backed by one validated .lfld asset image (asset.hpp), either its
// own bytes (from encoding, or a copy of a caller's buffer), a read-only memory
// map of a file, or a caller's buffer borrowed in place. Creating a Field never
// decodes it. A Field is immutable: every const member may be called from any
// number of threads at once. Share it as std::shared_ptr<const Field>.
//
// Time is measured in frames: t = seconds * fps. Sampling follows DESIGN.md:
// trilinear in space at the continuous index u = (p - origin) / h - 1/2; linear
// in time between frames floor(tau) and floor(tau) + 1 mod K, tau = t mod K
// (non-negative for any real t), so sample(t) == sample(t + K).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/asset.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/grid.hpp"

namespace loopfield {

/// How Field::from_memory treats the caller's buffer.
enum class BufferMode {
    copy,    ///< the Field copies the bytes; the buffer may be freed at once.
    borrow,  ///< the Field reads the buffer in place; it must stay valid and unchanged
             ///< for as long as the Field (or any Sampler on it) lives.
};

/// How Field::open brings an .lfld file into memory.
enum class FileAccess {
    map,   ///< memory-mapped, pages read when first touched. On POSIX a file truncated while a Field
           ///< maps it ends the process (SIGBUS) at the next touch past its new end (docs/errors.md).
    read,  ///< read whole into memory at open: nothing done to the file afterwards reaches the Field.
};

class Field {
public:
    /// Opens an .lfld file by memory-mapping it. Validates the header, the section
    /// table, the unit table and the provenance (checksums, sizes, offsets) before
    /// trusting anything; unit payloads are checked when first decoded (or by
    /// verify()). Opening does not decode. Throws Error naming the file and section.
    static std::shared_ptr<const Field> open(const std::string& path, FileAccess access = FileAccess::map);
    /// The same from an asset image in memory (see BufferMode); no alignment is required.
    static std::shared_ptr<const Field> from_memory(const void* data, std::size_t size,
                                                    BufferMode mode = BufferMode::copy);

    ~Field();
    Field(const Field&) = delete;
    Field& operator=(const Field&) = delete;

    const Grid& grid() const;
    int frame_count() const;  ///< K, the loop period in frames.
    double fps() const;
    double duration_seconds() const { return frame_count() / fps(); }
    glm::dvec3 bounds_min() const { return grid().bounds_min(); }
    glm::dvec3 bounds_max() const { return grid().bounds_max(); }

    Codec codec() const;
    double tolerance() const;      ///< the bound E requested at encoding (0 for raw and half).
    double max_speed() const;      ///< largest |v| over the loop (of the original frames).
    double max_rel_error() const;  ///< largest |decoded - original| / max_speed reached.
    double rms_rel_error() const;  ///< RMS over voxels and frames of |decoded - original| / max_speed.
    int brick() const;
    int frames_per_group() const;
    asset::FormatVersion format_version() const;  ///< the version the asset was written in
    glm::ivec3 brick_counts() const;  ///< bricks along x, y, z.
    int group_count() const;
    std::size_t unit_count() const;   ///< bricks * groups.
    /// How many units are stored as a constant vector, as exact float32 (fallback), coded.
    struct UnitCounts {
        std::size_t constant = 0, exact = 0, coded = 0;
    };
    UnitCounts unit_counts() const;

    /// The bake's provenance as a JSON object (input, flow line, blocks, schedule, fill, tool version).
    const std::string& provenance_json() const;

    std::size_t byte_size() const;     ///< the asset's bytes, headers and tables included.
    std::size_t dense_bytes() const;   ///< K * voxels * 3 * sizeof(float).
    double compression_ratio() const { return double(dense_bytes()) / double(byte_size()); }
    const std::uint8_t* data() const;  ///< the asset image, byte_size() bytes.

    /// Decodes frame k in [0, K) into `out`: 3 floats per voxel, x fastest (vx, vy, vz),
    /// 3 * voxel_count floats. `threads` > 1 decodes bricks in parallel (0 = hardware), on
    /// threads the Field keeps for the next call with the same count; a call made while another
    /// is decoding on them runs on its own thread. Throws Error on a bad k, a null out, or a unit whose checksum fails.
    void decode_frame(int k, float* out, int threads = 1) const;
    /// The same as IEEE float16 bits (round to nearest even), e.g. for an RGB16F 3D texture.
    void decode_frame_half(int k, std::uint16_t* out, int threads = 1) const;
    /// All K frames, as a Frame each (for tools and tests; allocates K dense frames).
    std::vector<Frame> decode_all(int threads = 0) const;

    /// Checks every unit's checksum and decodes it once. Throws Error naming the unit.
    void verify() const;

    /// Writes the asset to `path` through a temporary file in the same directory,
    /// renamed over `path` only when complete.
    void save(const std::string& path) const;

    /// Decodes unit (brick b, group g) into `out`: frames_in_group(g) frames of
    /// brick^3 voxels, 3 floats each, x fastest, with the full brick stride even where
    /// the brick is clipped at the grid's far faces (voxels outside the grid are 0).
    /// For samplers and tools; checks the unit's checksum.
    void decode_unit(std::size_t brick_index, int group, float* out) const;
    int frames_in_group(int group) const;

private:
    friend class FieldEncoder;  // makes a Field of the asset it wrote
    friend class Sampler;       // reads the units in place
    friend class FramePlayer;   // decodes frames keeping what the next ones need
    struct Impl;
    explicit Field(std::unique_ptr<Impl> impl);
    const Impl& impl() const { return *impl_; }
    std::unique_ptr<Impl> impl_;
};

namespace detail {
struct KeptDetails;
class ThreadPool;
}  // namespace detail

/// Plays a Field's frames for one consumer that asks for them mostly in order: an engine that
/// streams its 3D texture frame after frame. Per brick it keeps the details of the frames that
/// frames still to come are predicted from (pred assets, format 1.3), so a frame played in order
/// decodes little more than its own stream. Any order gives the right frame, only slower; the
/// values are Field::decode_frame's, bit for bit. Memory: kept_bytes(), about log2(frames per
/// group) frames of floats when playing forward (three for the default groups of 8). Not
/// thread-safe: one player per consumer, and any number of players may share one Field.
class FramePlayer {
public:
    /// `threads` as Field::decode_frame's (0 = hardware), started once for the player's life.
    /// Throws Error for a null field or a negative thread count.
    explicit FramePlayer(std::shared_ptr<const Field> field, int threads = 1);
    ~FramePlayer();
    FramePlayer(const FramePlayer&) = delete;
    FramePlayer& operator=(const FramePlayer&) = delete;

    /// Frame k into `out`, as Field::decode_frame; throws Error on a bad k, a null out, or a
    /// unit whose checksum fails.
    void decode_frame(int k, float* out);
    /// The same as IEEE float16 bits, as Field::decode_frame_half.
    void decode_frame_half(int k, std::uint16_t* out);

    const Field& field() const { return *field_; }
    int threads() const;
    std::size_t kept_bytes() const;  ///< what the player holds: details for the frames to come, stores to reuse.

private:
    std::shared_ptr<const Field> field_;
    std::unique_ptr<detail::ThreadPool> pool_;
    std::vector<detail::KeptDetails> kept_;
};

/// A field's K frames as a FrameSource, each decoded when it is asked for: to measure a loop,
/// bake from it, or export it like any input. Decoded through a FramePlayer on `threads`, so
/// frames read in order are cheap.
class FieldFrameSource final : public FrameSource {
public:
    /// Throws Error for a null field or a negative thread count.
    explicit FieldFrameSource(std::shared_ptr<const Field> field, int threads = 1);
    const Grid& grid() const override { return field_->grid(); }
    double fps() const override { return field_->fps(); }
    int frame_count() const override { return field_->frame_count(); }
    std::shared_ptr<const Frame> load(int index) override;  // throws Error naming an index out of range
    const std::shared_ptr<const Field>& field() const { return field_; }

private:
    std::shared_ptr<const Field> field_;
    FramePlayer player_;
};

}  // namespace loopfield
