#include "loopfield/io/frame_files.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <system_error>
#include <vector>

#include "loopfield/error.hpp"

namespace loopfield::io {
namespace fs = std::filesystem;
namespace {

// Frame numbers are long long: at most 18 decimal digits.
constexpr std::size_t kMaxDigits = 18;

// A file name split around its one frame-number field.
struct Pattern {
    std::string prefix;  // text before the number
    int width = 0;       // zero-padded width; 0 = as many digits as needed
    std::string suffix;  // text after the number
};

bool all_digits(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string format_number(long long number, int width) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%0*lld", width, number);
    return buf;
}

// "%04d" for a zero-padded width, "%d" otherwise: how a suggested pattern is written.
std::string printf_field(int width) { return width > 0 ? "%0" + std::to_string(width) + "d" : "%d"; }

// Parses the file-name part of "name.%04d.exr" / "name.####.exr" / "name.%d.exr"; false if it
// has no frame-number field, Error (naming `whole`) if the field is malformed.
bool parse_pattern(const std::string& name, Pattern& out, const std::string& whole) {
    const std::size_t hash = name.find('#');
    const std::size_t percent = name.find('%');
    if (hash == std::string::npos && percent == std::string::npos) return false;
    if (hash != std::string::npos && percent != std::string::npos)
        throw Error(whole + ": frame pattern mixes '#' and '%'; use one frame-number field, as in frame.%04d.exr "
                            "or frame.####.exr");
    std::size_t begin = 0, end = 0;
    if (hash != std::string::npos) {
        begin = hash;
        end = name.find_first_not_of('#', hash);
        if (end == std::string::npos) end = name.size();
        if (name.find('#', end) != std::string::npos)
            throw Error(whole + ": frame pattern holds more than one frame-number field (two runs of '#'); use one");
        if (end - begin > kMaxDigits)
            throw Error(whole + ": frame pattern's run of " + std::to_string(end - begin) + " '#' is wider than " +
                        std::to_string(kMaxDigits) + " digits");
        out.width = int(end - begin);
    } else {
        begin = percent;
        std::size_t i = percent + 1;
        std::string digits;
        while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) digits += name[i++];
        if (i >= name.size() || name[i] != 'd')
            throw Error(whole + ": frame pattern field must be %d or %0Nd (as in frame.%04d.exr)");
        if (!digits.empty() && digits[0] != '0')
            throw Error(whole + ": frame pattern %" + digits + "d pads with spaces; use %0" + digits +
                        "d (the field must be %d or %0Nd)");
        out.width = 0;
        if (!digits.empty()) {
            const std::string width = digits.substr(1);
            out.width = width.empty() || width.size() > 2 ? 0 : std::stoi(width);
            if (out.width < 1 || std::size_t(out.width) > kMaxDigits)
                throw Error(whole + ": frame pattern field %" + digits + "d needs a width 1-" +
                            std::to_string(kMaxDigits) + " after '%0', as in %04d");
        }
        end = i + 1;
        if (name.find('%', end) != std::string::npos)
            throw Error(whole + ": frame pattern holds more than one frame-number field (two '%' fields); use one");
    }
    out.prefix = name.substr(0, begin);
    out.suffix = name.substr(end);
    return true;
}

// The frame number of `name` under `p`, or -1 if the pattern does not produce this name
// (other prefix or suffix, or other padding: f.%04d.exr takes f.0012.exr, not f.12.exr).
long long match_number(const Pattern& p, const std::string& name) {
    if (name.size() <= p.prefix.size() + p.suffix.size() || name.compare(0, p.prefix.size(), p.prefix) != 0 ||
        name.compare(name.size() - p.suffix.size(), p.suffix.size(), p.suffix) != 0)
        return -1;
    const std::string digits = name.substr(p.prefix.size(), name.size() - p.prefix.size() - p.suffix.size());
    if (digits.size() > kMaxDigits || !all_digits(digits)) return -1;
    const long long number = std::stoll(digits);
    return format_number(number, p.width) == digits ? number : -1;
}

// A file name split at the last run of digits before its extension: the naming pattern around
// the number (width 0) and the digits. False if the name holds no digits.
bool split_at_number(const fs::path& file, Pattern& pattern, std::string& digits) {
    const std::string name = file.filename().string();
    const std::string stem = file.stem().string();
    const std::size_t last = stem.find_last_of("0123456789");
    if (last == std::string::npos) return false;
    std::size_t first = last;
    while (first > 0 && std::isdigit(static_cast<unsigned char>(stem[first - 1]))) --first;
    digits = stem.substr(first, last - first + 1);
    pattern = {stem.substr(0, first), 0, name.substr(last + 1)};
    return true;
}

std::string gap_text(const FrameFile& a, const FrameFile& b) {
    const std::string missing = b.number == a.number + 2
                                    ? "frame " + std::to_string(a.number + 1) + " is missing"
                                    : "frames " + std::to_string(a.number + 1) + " to " +
                                          std::to_string(b.number - 1) + " are missing";
    return missing + " between " + a.path + " and " + b.path;
}

// Sorts by number; refuses duplicates (naming both files) and, unless allowed, gaps (naming the
// files on either side of the first one, and how many frames are missing in all).
void sort_and_check(const std::string& input, std::vector<FrameFile>& files, const FrameFileOptions& options) {
    std::sort(files.begin(), files.end(), [](const FrameFile& a, const FrameFile& b) {
        return a.number != b.number ? a.number < b.number : a.path < b.path;
    });
    for (std::size_t i = 1; i < files.size(); ++i)
        if (files[i - 1].number == files[i].number)
            throw Error(input + ": " + files[i - 1].path + " and " + files[i].path + " both carry frame number " +
                        std::to_string(files[i].number));
    if (options.allow_gaps) return;
    for (std::size_t i = 1; i < files.size(); ++i) {
        if (files[i].number == files[i - 1].number + 1) continue;
        // Files are sorted and unique, so the count of missing numbers is the span minus the files.
        const long long in_all = files.back().number - files.front().number + 1 - (long long)files.size();
        const long long here = files[i].number - files[i - 1].number - 1;
        throw Error(input + ": gap in the frame numbering: " + gap_text(files[i - 1], files[i]) +
                    (in_all > here ? "; " + std::to_string(in_all) + " frames missing in all" : "") +
                    (options.gap_advice.empty() ? "" : "; " + options.gap_advice));
    }
}

std::vector<fs::path> directory_files(const fs::path& dir, const std::string& input) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(input + ": directory " + dir.string() + " does not exist");
    std::vector<fs::path> out;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec)) out.push_back(it->path());
    if (ec) throw Error(input + ": cannot list directory " + dir.string() + ": " + ec.message());
    std::sort(out.begin(), out.end());  // directory order is unspecified; messages should not be
    return out;
}

std::vector<FrameFile> files_matching(const std::string& input, const Pattern& p) {
    const fs::path parent = fs::path(input).parent_path();
    if (parent.string().find_first_of("#%") != std::string::npos)
        throw Error(input + ": the frame number may only appear in the file name, not the directory");
    std::vector<FrameFile> files;
    for (const fs::path& file : directory_files(parent.empty() ? fs::path(".") : parent, input)) {
        const std::string name = file.filename().string();
        const long long number = match_number(p, name);
        if (number >= 0) files.push_back({(parent / name).string(), number});
    }
    if (files.empty())
        throw Error(input + ": no file matches the frame pattern (looked in " +
                    (parent.empty() ? std::string(".") : parent.string()) + ")");
    return files;
}

// One naming pattern's files in a directory.
struct NameGroup {
    std::vector<FrameFile> files;
    int width = 0;  // zero-padded width seen in the names (for the suggested pattern); 0 = none
};

std::vector<FrameFile> files_in_directory(const std::string& input, const std::string& extension) {
    const std::string want = "." + extension;
    std::map<std::pair<std::string, std::string>, NameGroup> groups;  // by (prefix, suffix)
    std::vector<fs::path> unnumbered;
    for (const fs::path& file : directory_files(input, input)) {
        if (lower_extension(file.string()) != extension) continue;
        Pattern p;
        std::string digits;
        if (!split_at_number(file, p, digits)) {
            unnumbered.push_back(file);
            continue;
        }
        if (digits.size() > kMaxDigits)
            throw Error(input + ": " + file.string() + " has an implausible frame number (" + digits + ")");
        NameGroup& g = groups[{p.prefix, p.suffix}];
        g.files.push_back({file.string(), std::stoll(digits)});
        if (digits.size() > 1 && digits[0] == '0') g.width = int(digits.size());
    }
    if (groups.size() == 1 && unnumbered.empty()) return groups.begin()->second.files;
    if (groups.empty() && unnumbered.size() == 1) return {{unnumbered.front().string(), 0}};
    if (groups.empty()) throw Error(input + ": directory holds no " + want + " files");

    // Several sequences: list them (a few), and suggest a pattern for the largest.
    std::vector<std::string> listed;
    std::string suggestion;
    std::size_t largest = 0;
    for (const auto& [key, g] : groups) {
        const std::string pattern = key.first + printf_field(g.width) + key.second;
        listed.push_back(pattern + " (" + std::to_string(g.files.size()) + (g.files.size() == 1 ? " file)" : " files)"));
        if (g.files.size() > largest) largest = g.files.size(), suggestion = pattern;
    }
    for (const fs::path& file : unnumbered) listed.push_back(file.filename().string() + " (no frame number)");
    constexpr std::size_t kListed = 8;
    std::string list;
    for (std::size_t i = 0; i < std::min(listed.size(), kListed); ++i) list += (i ? ", " : "") + listed[i];
    if (listed.size() > kListed) list += ", and " + std::to_string(listed.size() - kListed) + " more";
    throw Error(input + ": directory holds more than one sequence (" + list + "); give a pattern such as " +
                (fs::path(input) / suggestion).string());
}

}  // namespace

std::string lower_extension(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    return ext.empty() ? ext : lower(ext.substr(1));
}

bool is_frame_pattern(const std::string& input) {
    Pattern p;
    return parse_pattern(fs::path(input).filename().string(), p, input);
}

std::string frame_file_name(const std::string& pattern, long long number) {
    const fs::path path(pattern);
    Pattern p;
    if (!parse_pattern(path.filename().string(), p, pattern))
        throw Error(pattern + ": not a frame pattern (use %04d or #### for the frame number)");
    if (number < 0) throw Error(pattern + ": frame number " + std::to_string(number) + " is negative");
    return (path.parent_path() / (p.prefix + format_number(number, p.width) + p.suffix)).string();
}

std::vector<FrameFile> find_frame_files(const std::string& input, const std::string& extension,
                                        const FrameFileOptions& options) {
    if (input.empty()) throw Error("frame files: input path is empty");
    const std::string ext = lower(extension.empty() || extension[0] != '.' ? extension : extension.substr(1));
    if (ext.empty()) throw Error(input + ": no file extension given for the frame files");
    std::error_code ec;
    std::vector<FrameFile> files;
    Pattern p;
    if (fs::is_directory(input, ec)) {
        files = files_in_directory(input, ext);
    } else if (parse_pattern(fs::path(input).filename().string(), p, input)) {
        files = files_matching(input, p);
    } else {
        if (!fs::is_regular_file(input, ec)) throw Error(input + ": file or directory does not exist");
        // One file: its number is informative only (a hash-like run of digits is not a frame number).
        std::string digits;
        const bool numbered = split_at_number(input, p, digits) && digits.size() <= kMaxDigits;
        return {{input, numbered ? std::stoll(digits) : 0}};
    }
    sort_and_check(input, files, options);
    return files;
}

std::vector<long long> missing_frame_numbers(const std::vector<FrameFile>& files) {
    long long count = 0;
    for (std::size_t i = 1; i < files.size(); ++i) {
        const FrameFile& a = files[i - 1];
        const FrameFile& b = files[i];
        if (b.number <= a.number)
            throw Error("missing_frame_numbers: files are not in increasing frame order (" + a.path + " is frame " +
                        std::to_string(a.number) + ", then " + b.path + " is frame " + std::to_string(b.number) + ")");
        count += b.number - a.number - 1;
        if (count > kMaxMissingFrames)
            throw Error("missing_frame_numbers: more than " + std::to_string(kMaxMissingFrames) +
                        " frames missing (" + gap_text(a, b) + "); these files are not one sequence");
    }
    std::vector<long long> missing;
    missing.reserve(std::size_t(count));
    for (std::size_t i = 1; i < files.size(); ++i)
        for (long long n = files[i - 1].number + 1; n < files[i].number; ++n) missing.push_back(n);
    return missing;
}

void remove_frames_from(const std::string& directory, const std::string& stem, const std::string& extension,
                        long long count) {
    const std::string prefix = stem + ".", suffix = "." + extension;
    std::vector<fs::path> stale;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(directory, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
            continue;
        const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
        if (digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        if (std::stoll(digits) >= count && entry.is_regular_file(ec)) stale.push_back(entry.path());
    }
    if (ec) throw Error(directory + ": cannot list the directory for an earlier sequence's frames (" + ec.message() + ")");
    for (const fs::path& path : stale)
        if (!fs::remove(path, ec) || ec)
            throw Error(path.string() + ": cannot remove this frame of an earlier, longer sequence (" + ec.message() + ")");
}

}  // namespace loopfield::io
