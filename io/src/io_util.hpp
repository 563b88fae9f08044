// loopfield::io internal — the small helpers every format's reader and writer shares.
#pragma once

#include <string>

#include <glm/vec3.hpp>

#include "loopfield/error.hpp"

namespace loopfield::io::detail {

/// Throws Error "<path>: <what>": every io message names its file first.
[[noreturn]] inline void fail(const std::string& path, const std::string& what) { throw Error(path + ": " + what); }

/// "64 x 32 x 16", for messages about sizes.
inline std::string dims_text(const glm::ivec3& d) {
    return std::to_string(d.x) + " x " + std::to_string(d.y) + " x " + std::to_string(d.z);
}

}  // namespace loopfield::io::detail
