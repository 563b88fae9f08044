// loopfield — the library version (the asset format has its own, in asset.hpp).
#pragma once

namespace loopfield {

/// "MAJOR.MINOR.PATCH" of the library that is linked, e.g. "0.1.0".
const char* version_string();

}  // namespace loopfield
