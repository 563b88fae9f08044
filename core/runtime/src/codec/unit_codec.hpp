// Decoding of one unit (one brick x one frame group), every codec, and the unit shapes and modes
// the encoder (core/bake/src/codec/unit_encode.hpp) shares.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "loopfield/codec.hpp"

namespace loopfield::detail {

/// How a unit is stored; recorded per unit in the asset's unit table.
enum class UnitMode : std::uint32_t {
    coded = 0,     ///< by the field's codec.
    constant = 1,  ///< one vector (3 float32) for every voxel and frame: quiet regions.
    exact = 2,     ///< float32 per value: the fallback when a codec cannot meet the bound.
    coded_frames = 3,      ///< by the field's codec, one entropy stream per frame (pred, format 1.1).
    coded_frames_xyz = 4,  ///< as coded_frames, each level's points coded along x, y, then z (pred, format 1.2).
    detail_frames_xyz = 5,  ///< as coded_frames_xyz, with time prediction of the frames' details (pred, format 1.3).
};
inline constexpr std::uint32_t unit_mode_count = 6;

/// Whether units of this mode hold one entropy stream per frame (codec pred, format 1.1 on).
inline bool frame_streams(UnitMode m) {
    return m == UnitMode::coded_frames || m == UnitMode::coded_frames_xyz || m == UnitMode::detail_frames_xyz;
}

/// The unit's actual extent: the brick clipped to the grid, and its group's frame count.
struct UnitShape {
    int nx = 1, ny = 1, nz = 1, nt = 1;
    std::size_t voxels() const { return std::size_t(nx) * std::size_t(ny) * std::size_t(nz); }
    std::size_t values() const { return voxels() * std::size_t(nt) * 3; }
};

/// Where decoded values go, in floats: value (x, y, z, t, c) is written at
/// out[c + x * 3 + y * row + z * slice + t * frame].
struct OutLayout {
    std::size_t row = 0, slice = 0, frame = 0;
    /// `out` is the caller's alone while it is decoded, and 4 floats past any value may be read
    /// (never written): a decoder may then rebuild values in place (pred, format 1.3).
    bool in_place = false;
};

/// What one-frame decodes of one unit keep for the next (FramePlayer): the details of the frames
/// that frames after the last one asked for are predicted from (pred, format 1.3), so a frame
/// found here is not decoded again. Belongs to one unit; empty vectors are frames not kept.
struct KeptDetails {
    std::size_t unit = SIZE_MAX;
    std::vector<std::vector<float>> frames;  // by frame in the group
    std::vector<std::vector<float>> spare;   // stores let go, reused before any is allocated (and zeroed)
    /// Moves every kept frame's store to the spares: for another unit of the same brick.
    void let_go() {
        for (std::vector<float>& f : frames)
            if (!f.empty()) spare.push_back(std::exchange(f, {}));
    }
    std::size_t bytes() const {
        std::size_t b = 0;
        for (const std::vector<float>& f : frames) b += f.size() * sizeof(float);
        for (const std::vector<float>& f : spare) b += f.size() * sizeof(float);
        return b;
    }
};

/// Decodes a payload into `out` (see OutLayout). `only_frame` >= 0 asks for that frame
/// alone (other frames of `out` are left unspecified and may be written); -1 for all.
/// `kept` (this unit's, or null) serves and keeps frames between one-frame decodes; other
/// modes and codecs ignore it. Throws Error (naming `what`) on a payload inconsistent with the shape.
void decode_unit(Codec codec, UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what,
                 KeptDetails* kept = nullptr);

/// Largest payload any codec can produce for a unit of `shape` (for validating a table).
std::size_t max_payload_bytes(const UnitShape& shape);

// Codec decoders (one file each).
/// Units of the frame_streams modes.
void pred_decode(UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what,
                 KeptDetails* kept = nullptr);
/// Format 1.0's pred units (mode coded): one entropy stream for the whole unit.
void pred_decode_single_stream(const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                               float abs_bound, float* out, const OutLayout& layout, int only_frame,
                               const char* what);
void zfp_decode(bool four_d, const std::uint8_t* payload, std::size_t size, const UnitShape& shape, float* out,
                const OutLayout& layout, int only_frame, const char* what);

}  // namespace loopfield::detail
