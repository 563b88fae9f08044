// loopfield — write a file so that a failure, a crash or a kill never leaves a half file under its
// name, nor a temporary file beside it.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace loopfield {

/// Calls `write` with a stream on a new file in the same directory as `path`, flushes it to disk
/// (fsync), and moves it over `path` in one step. Until then `path` keeps what it had (the previous
/// file, byte for byte, or nothing):
///  - On any failure (an exception from `write`, a failed write such as a full disk, a failed
///    flush or rename) the new file is discarded and the exception propagates. The library's own
///    failures are FileError "<path>: <what>: <reason>; not written (the file already there is
///    unchanged)" or "...; not written (no file created)", with the errno; an exception of
///    `write`'s propagates as it is.
///  - A process killed while writing leaves no temporary file: on Linux the new file has no name
///    until the instant before the rename (O_TMPFILE); elsewhere, or where the file system lacks
///    O_TMPFILE, it is `<path>.tmp-<16 hex digits>`, locked while its writer lives, and removed
///    by the next write of any loopfield process into that directory.
/// The stream throws FileError at the first failed write (its exceptions() include badbit).
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace loopfield
