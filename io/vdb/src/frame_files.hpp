// Private to loopfield_vdb: finding a numbered sequence of files on disk.
#pragma once

#include <string>
#include <vector>

namespace loopfield::io::detail {

struct NumberedFile {
    int number = 0;
    std::string path;
};

/// The files of a frame sequence, sorted by frame number. `input` is one file,
/// a directory (every file ending in `extension`, numbered by the last run of
/// digits in its name; all must share one naming pattern), or a pattern with
/// one printf integer field (%d, %4d, %04d) or one run of '#' (zero-padded to
/// the run's length). Throws Error: nothing matches, two patterns in one
/// directory, the same frame number twice, a malformed pattern.
std::vector<NumberedFile> find_frame_files(const std::string& input, const std::string& extension);

/// Frame numbers missing between the first and last file (files sorted).
std::vector<int> missing_frame_numbers(const std::vector<NumberedFile>& files);

}  // namespace loopfield::io::detail
