// loopfield — the one exception type the library throws.
#pragma once

#include <stdexcept>
#include <string>

namespace loopfield {

/// Thrown by every public entry point on invalid input or a failed operation.
/// The message names the problem: which file, which field, which value.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace loopfield
