// A .vdb file's structure, checked before OpenVDB parses it (vdb_check.cpp says what and why).
#pragma once

#include <string>

namespace loopfield::io::detail {

/// Walks the file as OpenVDB 10 would read it and throws Error naming the file, the grid or
/// metadata entry, and the size, for any size the file cannot back; also for a file version other
/// than 222 to 224, a grid type other than the standard float, double, int32, int64, vec3i, vec3s
/// and vec3d trees, or a layout OpenVDB would misread (a fixed-size metadata value of another
/// size, raw data of another length than its values). Allocates nothing sized by the file beyond
/// node masks (at most 4 KiB each, as many as the file's bytes back).
void check_vdb_file(const std::string& path);

}  // namespace loopfield::io::detail
