// loopfield CLI — world points for `sample` (and the flow line for `bake`): "x,y,z x,y,z ..." text,
// and (N, 3) NumPy arrays in and out.
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace loopfield::cli {

/// "x,y,z x,y,z ..." (points apart by white space). Throws UsageError "OPTION: point 'P' is not x,y,z"
/// naming the first bad point, or "OPTION: no points" for empty text; non-finite values are refused.
std::vector<glm::dvec3> parse_points(const std::string& option, const std::string& text);

/// An (N, 3) float32 or float64 .npy (C order, little-endian, N >= 1). Throws Error naming the file
/// and what it holds instead (the shape, the dtype), or the first point that is not finite.
///
/// A stand-in until loopfield::io reads arrays other than frames: io/npy.hpp reads only
/// (frames, nz, ny, nx, 3) float32.
std::vector<glm::dvec3> read_points_npy(const std::string& path);

/// Writes values as an (N, 3) float32 .npy, through a temporary file renamed into place.
void write_vectors_npy(const std::string& path, const std::vector<glm::vec3>& values);

}  // namespace loopfield::cli
