// loopfield::io internal — the .npy container shared by the frame files (npy.cpp) and the (N, 3)
// point arrays (points.cpp): the prefix and header dict read and checked, float32 arrays written.
#pragma once

#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace loopfield::io::detail {

struct NpyHeader {
    std::string descr;               ///< the dtype, e.g. "<f4"
    std::vector<std::int64_t> shape;
    std::streamoff data_begin = 0;   ///< where the array's data starts
    std::streamoff file_size = 0;
};

/// Reads the magic, the version (1.0 to 3.0) and the header dict of the .npy on `in`, positioned
/// anywhere; refuses a Fortran-order array. Throws Error naming `path`.
NpyHeader read_npy_header(std::istream& in, const std::string& path);

/// "(a, b, c)", for messages about an array's shape.
std::string shape_text(const std::vector<std::int64_t>& shape);

/// Writes a little-endian float32 C-order array of `shape` (NPY 1.0, its data 64-byte aligned):
/// `write_data` writes the values after the header. Through a temporary file renamed into place.
void write_npy_float32(const std::string& path, const std::vector<std::int64_t>& shape,
                       const std::function<void(std::ostream&)>& write_data);

}  // namespace loopfield::io::detail
