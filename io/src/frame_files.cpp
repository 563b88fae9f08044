#include "loopfield/io/frame_files.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "loopfield/error.hpp"

namespace loopfield::io {
namespace fs = std::filesystem;
namespace {

// A file-name pattern split around its one frame-number conversion.
struct Pattern {
    std::string prefix;  // text before the number
    int width = 0;       // zero-padded width; 0 = as many digits as needed
    std::string suffix;  // text after the number
};

// Parses "name.%04d.exr" / "name.####.exr" / "name.%d.exr"; false if there is no conversion.
bool parse_pattern(const std::string& name, Pattern& out, const std::string& whole) {
    const std::size_t hash = name.find('#');
    const std::size_t percent = name.find('%');
    if (hash == std::string::npos && percent == std::string::npos) return false;
    std::size_t begin = 0, end = 0;
    if (hash != std::string::npos && (percent == std::string::npos || hash < percent)) {
        begin = hash;
        end = name.find_first_not_of('#', hash);
        if (end == std::string::npos) end = name.size();
        out.width = int(end - begin);
    } else {
        begin = percent;
        std::size_t i = percent + 1;
        std::string digits;
        while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) digits += name[i++];
        if (i >= name.size() || name[i] != 'd')
            throw Error(whole + ": frame pattern must use %d or %0Nd (e.g. frame.%04d.exr)");
        if (!digits.empty() && digits[0] != '0')
            throw Error(whole + ": frame pattern %" + digits + "d pads with spaces; use %0" + digits + "d");
        out.width = digits.empty() ? 0 : std::stoi(digits);
        end = i + 1;
    }
    out.prefix = name.substr(0, begin);
    out.suffix = name.substr(end);
    if (out.suffix.find_first_of("#%") != std::string::npos || out.prefix.find_first_of("#%") != std::string::npos)
        throw Error(whole + ": frame pattern holds more than one frame-number conversion");
    return true;
}

std::string format_number(long long number, int width) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%0*lld", width, number);
    return buf;
}

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

// Sorts by number and refuses duplicates and gaps, naming the files on either side.
void check_numbering(const std::string& input, std::vector<FrameFile>& files) {
    if (files.empty()) throw Error(input + ": no frame files found");
    std::sort(files.begin(), files.end(), [](const FrameFile& a, const FrameFile& b) {
        return a.number != b.number ? a.number < b.number : a.path < b.path;
    });
    for (std::size_t i = 1; i < files.size(); ++i) {
        const FrameFile& a = files[i - 1];
        const FrameFile& b = files[i];
        if (a.number == b.number)
            throw Error(input + ": " + a.path + " and " + b.path + " both carry frame number " +
                        std::to_string(a.number));
        if (b.number != a.number + 1) {
            const std::string missing = b.number == a.number + 2
                                            ? "frame " + std::to_string(a.number + 1) + " is missing"
                                            : "frames " + std::to_string(a.number + 1) + " to " +
                                                  std::to_string(b.number - 1) + " are missing";
            throw Error(input + ": gap in the frame numbering: " + missing + " between " + a.path + " and " + b.path);
        }
    }
}

std::vector<fs::path> directory_files(const fs::path& dir, const std::string& input) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(input + ": directory " + dir.string() + " does not exist");
    std::vector<fs::path> out;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec)) out.push_back(it->path());
    if (ec) throw Error(input + ": cannot list directory " + dir.string() + ": " + ec.message());
    return out;
}

}  // namespace

bool is_frame_pattern(const std::string& input) {
    Pattern p;
    return parse_pattern(fs::path(input).filename().string(), p, input);
}

std::string frame_file_name(const std::string& pattern, long long number) {
    const fs::path path(pattern);
    Pattern p;
    if (!parse_pattern(path.filename().string(), p, pattern))
        throw Error(pattern + ": not a frame pattern (use %04d or #### for the frame number)");
    return (path.parent_path() / (p.prefix + format_number(number, p.width) + p.suffix)).string();
}

std::vector<FrameFile> find_frame_files(const std::string& input, const std::string& extension) {
    const fs::path path(input);
    std::error_code ec;
    std::vector<FrameFile> files;
    Pattern p;
    if (parse_pattern(path.filename().string(), p, input)) {
        if (path.parent_path().string().find_first_of("#%") != std::string::npos)
            throw Error(input + ": the frame number may only appear in the file name, not the directory");
        const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
        for (const fs::path& file : directory_files(dir, input)) {
            const std::string name = file.filename().string();
            if (name.size() <= p.prefix.size() + p.suffix.size() || name.compare(0, p.prefix.size(), p.prefix) != 0 ||
                name.compare(name.size() - p.suffix.size(), p.suffix.size(), p.suffix) != 0)
                continue;
            const std::string digits = name.substr(p.prefix.size(), name.size() - p.prefix.size() - p.suffix.size());
            if (digits.size() > 18 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
            const long long number = std::stoll(digits);
            if (format_number(number, p.width) != digits) continue;  // other padding: not this pattern's file
            files.push_back({(path.parent_path() / name).string(), number});
        }
        if (files.empty()) throw Error(input + ": no files match the frame pattern");
    } else if (fs::is_directory(path, ec)) {
        const std::string want = "." + lower(extension);
        for (const fs::path& file : directory_files(path, input)) {
            if (lower(file.extension().string()) != want) continue;
            const std::string stem = file.stem().string();
            const std::size_t last = stem.find_last_of("0123456789");
            if (last == std::string::npos)
                throw Error(input + ": " + file.string() + " has no frame number in its name");
            std::size_t first = last;
            while (first > 0 && std::isdigit(static_cast<unsigned char>(stem[first - 1]))) --first;
            const std::string digits = stem.substr(first, last - first + 1);
            if (digits.size() > 18) throw Error(input + ": " + file.string() + " has an implausible frame number");
            files.push_back({file.string(), std::stoll(digits)});
        }
        if (files.empty()) throw Error(input + ": directory holds no ." + lower(extension) + " files");
    } else {
        if (!fs::is_regular_file(path, ec)) throw Error(input + ": file does not exist");
        return {{input, 0}};
    }
    check_numbering(input, files);
    return files;
}

}  // namespace loopfield::io
