#include "loopfield/version.hpp"

namespace loopfield {

const char* version_string() { return LOOPFIELD_VERSION_STRING; }

}  // namespace loopfield
