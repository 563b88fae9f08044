// loopfield — finding the files of a frame sequence: one file per frame.
#pragma once

#include <string>
#include <vector>

namespace loopfield::io {

/// One file of a numbered frame sequence.
struct FrameFile {
    std::string path;
    long long number = 0;  // the frame number in the file name
};

/// True if `input` names a sequence rather than one file: it holds a printf
/// conversion (%d, %04d) or a run of '#' (#### = four digits, zero-padded).
bool is_frame_pattern(const std::string& input);

/// The files of a sequence, sorted by frame number. `input` is
///  - a pattern (see is_frame_pattern) in an existing directory: every file
///    whose name the pattern produces for some frame number;
///  - a directory: every file in it with the given extension (e.g. "exr",
///    compared case-insensitively), numbered by the last run of digits in its
///    name;
///  - anything else: that one file (which must exist), number 0.
/// Throws Error naming the input when nothing matches, when two files carry
/// the same number, or when the numbering has a gap ("frame 13 is missing
/// between a.0012.exr and a.0014.exr").
std::vector<FrameFile> find_frame_files(const std::string& input, const std::string& extension);

/// The file name the pattern gives for frame `number` ("out/f.%04d.exr", 7 ->
/// "out/f.0007.exr"); a '#' run is replaced by the zero-padded number.
/// Throws Error if `pattern` is not a frame pattern.
std::string frame_file_name(const std::string& pattern, long long number);

}  // namespace loopfield::io
