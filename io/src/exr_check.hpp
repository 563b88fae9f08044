// An EXR file's header, checked before OpenEXR parses it: OpenEXR 3.1 allocates each attribute at
// the size the file states, and its chunk table from the data window, before it reads either.
#pragma once

#include <string>

namespace loopfield::io::detail {

/// Throws Error naming the file, the attribute and the size for an attribute the file cannot
/// back, and for a single-part scanline image whose chunk table does not fit in the file (from
/// its data window and compression). A tiled, deep or multi-part file is refused as the reader
/// refuses it (a frame atlas is one scanline image), before OpenEXR builds its tables. A file that
/// does not start as an EXR is left to OpenEXR, which refuses it from its magic number.
void check_exr_file(const std::string& path);

}  // namespace loopfield::io::detail
