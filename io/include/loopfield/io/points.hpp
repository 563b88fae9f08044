// loopfield — world points and per-point vectors: "x,y,z x,y,z ..." text, and (N, 3) NumPy arrays
// in and out (the points a tool samples a loop at, the velocities it finds there).
#pragma once

#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace loopfield::io {

/// "x,y,z x,y,z ..." (points apart by white space). Throws Error "point 'P' is not x,y,z" naming the
/// first bad point, "point 'P' is not finite", or "no points" for text without one.
std::vector<glm::dvec3> parse_points(const std::string& text);

/// An (N, 3) float32 or float64 .npy (C order, little-endian, N >= 1). Throws Error naming the file
/// and what it holds instead (the shape, the dtype), or the first point that is not finite.
std::vector<glm::dvec3> read_points_npy(const std::string& path);

/// Writes values as an (N, 3) float32 .npy, through a temporary file renamed into place.
void write_vectors_npy(const std::string& path, const std::vector<glm::vec3>& values);

}  // namespace loopfield::io
