// loopfield — NumPy .npy frames: float32, C order, shape (frames, nz, ny, nx, 3).
//
// A small, strict reader and writer of NPY format versions 1.0-3.0. Anything
// else — another dtype, big-endian, Fortran order, another rank — is refused
// with a message naming the file and what was found.
#pragma once

#include <string>

#include "loopfield/grid.hpp"

namespace loopfield::io {

/// Reads frames from `path`. The file carries no grid placement, so origin and
/// voxel size come from `placement` (its dims are replaced by the file's); the
/// frame rate is `fps` (finite, > 0). Every frame is validated (no NaN or Inf);
/// every error, the placement's included, names the file.
Sequence read_npy(const std::string& path, const Grid& placement = {}, double fps = 24.0);

/// Writes the sequence's frames as (frames, nz, ny, nx, 3) float32; written to
/// a temporary file beside `path` and renamed, so no half file is ever left.
void write_npy(const std::string& path, const Sequence& sequence);

}  // namespace loopfield::io
