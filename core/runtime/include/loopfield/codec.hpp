// loopfield — per-unit codecs of the compressed looped field.
//
// A looped field of K frames is cut into bricks of `brick`^3 voxels (clipped at
// the grid's far faces) and, along time, into groups of `frames_per_group`
// frames (the last group may be shorter). One brick x one frame group is a
// *unit*: it is encoded and decoded independently of every other unit, so a
// sample touches only the units around it.
//
// Error bound, the same for every lossy codec: `tolerance` E is the largest
// |decoded - original| (vector length) over all voxels and frames, relative to
// the largest speed in the field. The encoder verifies every unit after
// encoding it and falls back to an exact representation for a unit (or voxel)
// that would exceed the bound, so the bound always holds; the asset records the
// error actually reached (Field::max_rel_error / rms_rel_error).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace loopfield {

/// The codec of a field's units. The numeric values are stored in the asset
/// and never change once assigned.
enum class Codec : std::uint8_t {
    raw = 0,      ///< float32 per component; exact.
    half = 1,     ///< IEEE float16 per component; exact up to float16 rounding (no tolerance).
    quant8 = 2,   ///< per-unit range per component + 8-bit integers; error-bounded (falls back per unit).
    quant16 = 3,  ///< per-unit range per component + 16-bit integers; error-bounded.
    zfp3d = 4,    ///< libzfp fixed accuracy, one 3D block per frame and component of the unit.
    zfp4d = 5,    ///< libzfp fixed accuracy, one 4D block (x, y, z, time) per component of the unit.
    pred = 6,     ///< ours: hierarchical interpolation prediction in time and space, quantised
                  ///< residuals, zstd; constant (quiet) units stored as one vector. The best lossy codec.
};

/// "raw", "half", "quant8", "quant16", "zfp3d", "zfp4d", "pred".
const char* codec_name(Codec codec);
/// Parses a name printed by codec_name (also "zfp" = zfp4d). Throws Error listing the valid names.
Codec parse_codec(const std::string& name);
/// Every codec, in numeric order.
std::vector<Codec> all_codecs();
/// True for the codecs that take a tolerance (quant8, quant16, zfp3d, zfp4d, pred).
bool codec_is_lossy(Codec codec);

/// The lossy codec chosen when only a tolerance is given.
inline constexpr Codec best_lossy_codec = Codec::pred;

struct EncodeOptions {
    /// Default when neither codec nor tolerance is given: `pred` at 0.5 %.
    Codec codec = best_lossy_codec;
    /// Relative error bound E for lossy codecs (see above), in (0, 1). Ignored by raw and half.
    double tolerance = 0.005;
    /// Brick edge in voxels, a power of two in [4, 64]. 16 by default: large enough that the per-unit
    /// overhead and the coarse prediction levels cost little, small enough that a
    /// sample decodes a few hundred kilobytes at most.
    int brick = 16;
    /// Frames per unit along time, in [1, 64]. Consecutive frames differ little, so
    /// longer groups compress better; a whole unit is decoded at once by the Sampler.
    int frames_per_group = 8;
    /// Encoder threads; 0 = hardware concurrency.
    int threads = 0;
    /// zstd level of the entropy stage (pred), in [1, 19].
    int zstd_level = 15;
    /// The encoder holds a frame group's dense frames (frames_per_group x voxels x 12 bytes) in
    /// memory up to this size; a larger group (8 frames of 256^3 voxels are 1.6 GB) goes to an
    /// unnamed temporary file and is read back one layer of bricks at a time, so memory stays
    /// near one layer's frames. The asset is the same either way. 0 = always in memory.
    std::size_t max_group_bytes = std::size_t(512) << 20;

    /// Throws Error naming the bad field and value (tolerance <= 0, NaN or >= 1 for a
    /// lossy codec, a brick or group size out of range, negative threads, ...).
    void validate() const;
};

}  // namespace loopfield
