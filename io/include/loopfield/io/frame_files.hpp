// loopfield — finding the files of a frame sequence: one file per frame.
// The one implementation used by every reader (EXR, .vf, .fga, OpenVDB) and by `loopfield export`.
#pragma once

#include <string>
#include <vector>

namespace loopfield::io {

/// One file of a numbered frame sequence.
/// The extension of the file name in `path`, lower case, without the dot:
/// "exr" for "shots/Fire.0001.EXR", "" for "README" or "dir.d/". The one
/// case-insensitive extension test every reader, writer and the CLI use.
std::string lower_extension(const std::string& path);

/// One file of a numbered frame sequence.
struct FrameFile {
    std::string path;
    long long number = 0;  // the frame number in the file name
};

struct FrameFileOptions {
    /// Return a sequence whose numbering has gaps (list them with
    /// missing_frame_numbers) instead of refusing it.
    bool allow_gaps = false;
    /// What the caller can do about a gap, appended to the gap error
    /// ("fill gaps by interpolation with --fill-gaps"); empty: nothing.
    std::string gap_advice;
};

/// True if `input` names a sequence rather than one file: its file name holds
/// a printf conversion (%d, %04d) or a run of '#' (#### = four digits,
/// zero-padded). Throws Error if the conversion is malformed.
bool is_frame_pattern(const std::string& input);

/// The files of a sequence, sorted by frame number. `input` is
///  - a directory: every file in it with `extension` ("exr" or ".exr",
///    compared case-insensitively), numbered by the last run of digits in its
///    name. All must share one naming pattern: a directory holding two
///    (fire_0001.vdb and smoke_0001.vdb, or a file with no number beside
///    numbered ones) is an error listing them and suggesting a pattern. One
///    file without a number is frame 0;
///  - a pattern (see is_frame_pattern) in an existing directory: every file
///    whose name the pattern produces for some frame number (f.%04d.exr takes
///    f.0012.exr, not f.12.exr);
///  - anything else: that one file (which must exist), numbered by the last
///    run of digits in its name, else 0.
/// Throws Error naming the input when nothing matches, when two files carry
/// the same number (naming both), when a pattern is malformed, and, unless
/// options.allow_gaps, when the numbering has a gap ("frame 13 is missing
/// between a.0012.exr and a.0014.exr").
std::vector<FrameFile> find_frame_files(const std::string& input, const std::string& extension,
                                        const FrameFileOptions& options = {});

/// The frame numbers missing between the first and the last file, in order
/// (files sorted by number, as find_frame_files returns them). Throws Error
/// naming the files if they are not in increasing order, or if more than
/// kMaxMissingFrames are missing (files that cannot be one sequence).
std::vector<long long> missing_frame_numbers(const std::vector<FrameFile>& files);
inline constexpr long long kMaxMissingFrames = 1000000;

/// The file name the pattern gives for frame `number` ("out/f.%04d.exr", 7 ->
/// "out/f.0007.exr"); a '#' run is replaced by the zero-padded number.
/// Throws Error if `pattern` is not a frame pattern or `number` is negative.
std::string frame_file_name(const std::string& pattern, long long number);

/// Removes `directory/stem.N.extension` files (N digits) numbered `count` and up: what an earlier,
/// longer sequence of the same name left past the frames just written. Other files stay. Throws
/// Error naming a file that cannot be removed.
void remove_frames_from(const std::string& directory, const std::string& stem, const std::string& extension,
                        long long count);

}  // namespace loopfield::io
