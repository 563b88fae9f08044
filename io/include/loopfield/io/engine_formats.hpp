// loopfield — static vector-field files that game engines import (DESIGN.md "Formats at the edges").
//
// Unity VFX Graph .vf: 4 bytes 'VF_V', three little-endian uint16 sizes X, Y, Z,
//   then float32 (vx, vy, vz) per voxel, X fastest: exactly 10 + 12·X·Y·Z bytes.
//   No placement, no time: one file per frame.
// Unreal .fga: ASCII, comma-separated: X, Y, Z sizes, min x, y, z, max x, y, z
//   (the field's bounding box), then X·Y·Z·3 floats, X fastest. Unreal caps
//   each axis at 128. One file per frame.
#pragma once

#include <string>

#include "loopfield/grid.hpp"
#include "loopfield/io/box_frame.hpp"

namespace loopfield::io {

/// Unity .vf. write_vf refuses sizes over 65535 and non-finite values;
/// read_vf refuses a bad magic, a zero size, a size that is not 10 + 12·X·Y·Z
/// bytes, and NaN or Inf, naming the file. The file's bytes round-trip exactly.
void write_vf(const std::string& path, const glm::ivec3& dims, const Frame& frame);
BoxFrame read_vf(const std::string& path);  // bounds: [0, dims] (the file has none)

/// Unreal .fga. Floats are written with 9 significant digits, so a written
/// float32 reads back bit-identical. write_fga refuses an empty or inverted box;
/// read_fga refuses malformed numbers, a wrong value count, and NaN or Inf,
/// naming the file and the value's position.
void write_fga(const std::string& path, const BoxFrame& field);
BoxFrame read_fga(const std::string& path);

/// Unreal's per-axis limit for .fga vector fields.
constexpr int kUnrealFgaMaxAxis = 128;

}  // namespace loopfield::io
