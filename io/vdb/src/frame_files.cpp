#include "frame_files.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <system_error>

#include "loopfield/error.hpp"

namespace loopfield::io::detail {
namespace {

namespace fs = std::filesystem;

// A file name with one frame-number field: prefix, digits, suffix.
struct NamePattern {
    std::string prefix;
    std::string suffix;
    int width = 0;  // > 0: zero-padded to at least this many digits; 0: no padding
};

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool all_digits(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// The frame number of `name` under `pattern`, or -1 if the name does not match.
int match_number(const NamePattern& p, const std::string& name) {
    if (name.size() <= p.prefix.size() + p.suffix.size()) return -1;
    if (name.compare(0, p.prefix.size(), p.prefix) != 0) return -1;
    if (name.compare(name.size() - p.suffix.size(), p.suffix.size(), p.suffix) != 0) return -1;
    const std::string digits = name.substr(p.prefix.size(), name.size() - p.prefix.size() - p.suffix.size());
    if (!all_digits(digits) || digits.size() > 9) return -1;
    // Formatting the number again must give the same digits (so %04d does not match "88" or "00088").
    const bool padded_ok = p.width > 0 ? (digits.size() == std::size_t(p.width) ||
                                          (digits.size() > std::size_t(p.width) && digits[0] != '0'))
                                       : (digits.size() == 1 || digits[0] != '0');
    return padded_ok ? std::stoi(digits) : -1;
}

// Parses the file-name part of a printf ("%04d") or '#' ("####") pattern; false if it has no field.
bool parse_pattern(const std::string& input, const std::string& name, NamePattern& out) {
    const std::size_t hash = name.find('#');
    const std::size_t pct = name.find('%');
    if (hash == std::string::npos && pct == std::string::npos) return false;
    if (hash != std::string::npos && pct != std::string::npos)
        throw Error(input + ": pattern mixes '#' and '%'; use one frame-number field");
    if (hash != std::string::npos) {
        const std::size_t end = name.find_first_not_of('#', hash);
        const std::size_t stop = end == std::string::npos ? name.size() : end;
        if (name.find('#', stop) != std::string::npos)
            throw Error(input + ": pattern has two runs of '#'; use one frame-number field");
        out = {name.substr(0, hash), name.substr(stop), int(stop - hash)};
        return true;
    }
    // printf: %d or %0Nd, exactly one.
    std::size_t i = pct + 1;
    int width = 0;
    if (i < name.size() && name[i] == '0') {
        ++i;
        while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) width = width * 10 + (name[i++] - '0');
        if (width < 1 || width > 9) throw Error(input + ": pattern field needs a width 1-9 after '%0', as in %04d");
    }
    if (i >= name.size() || name[i] != 'd')
        throw Error(input + ": pattern field must be %d or %0Nd (as in fluid_data_%04d.vdb)");
    if (name.find('%', i) != std::string::npos) throw Error(input + ": pattern has two '%' fields; use one");
    out = {name.substr(0, pct), name.substr(i + 1), width};
    return true;
}

void sort_and_check_unique(const std::string& input, std::vector<NumberedFile>& files) {
    std::sort(files.begin(), files.end(), [](const NumberedFile& a, const NumberedFile& b) {
        return a.number < b.number;
    });
    for (std::size_t i = 1; i < files.size(); ++i)
        if (files[i].number == files[i - 1].number)
            throw Error(input + ": frame " + std::to_string(files[i].number) + " appears twice (" +
                        files[i - 1].path + " and " + files[i].path + ")");
}

std::vector<NumberedFile> match_in_directory(const std::string& input, const fs::path& dir,
                                             const NamePattern& pattern) {
    std::error_code ec;
    if (!fs::is_directory(dir.empty() ? fs::path(".") : dir, ec))
        throw Error(input + ": directory '" + dir.string() + "' does not exist");
    std::vector<NumberedFile> files;
    for (const auto& entry : fs::directory_iterator(dir.empty() ? fs::path(".") : dir)) {
        if (!entry.is_regular_file()) continue;
        const int number = match_number(pattern, entry.path().filename().string());
        if (number >= 0) files.push_back({number, (dir / entry.path().filename()).string()});
    }
    if (files.empty()) throw Error(input + ": no file matches the pattern");
    sort_and_check_unique(input, files);
    return files;
}

// Splits a name at its last run of digits: the pattern with that run as the field.
bool numbered_name(const std::string& name, const std::string& extension, NamePattern& pattern, int& number) {
    const std::string stem = name.substr(0, name.size() - extension.size());
    const std::size_t last = stem.find_last_of("0123456789");
    if (last == std::string::npos) return false;
    std::size_t first = last;
    while (first > 0 && std::isdigit(static_cast<unsigned char>(stem[first - 1]))) --first;
    if (last - first + 1 > 9) return false;
    pattern = {stem.substr(0, first), name.substr(last + 1), 0};
    number = std::stoi(stem.substr(first, last - first + 1));
    return true;
}

std::vector<NumberedFile> scan_directory(const std::string& input, const std::string& extension) {
    std::map<std::pair<std::string, std::string>, std::vector<NumberedFile>> by_pattern;
    std::vector<std::string> unnumbered;
    for (const auto& entry : fs::directory_iterator(input)) {
        if (!entry.is_regular_file()) continue;
        const std::string name = entry.path().filename().string();
        if (name.size() <= extension.size() ||
            lower(name.substr(name.size() - extension.size())) != lower(extension))
            continue;
        NamePattern p;
        int number = 0;
        if (numbered_name(name, extension, p, number))
            by_pattern[{p.prefix, p.suffix}].push_back({number, entry.path().string()});
        else
            unnumbered.push_back(entry.path().string());
    }
    if (by_pattern.empty() && unnumbered.size() == 1) return {{0, unnumbered.front()}};
    if (by_pattern.size() == 1 && unnumbered.empty()) {
        auto files = by_pattern.begin()->second;
        sort_and_check_unique(input, files);
        return files;
    }
    if (by_pattern.empty() && unnumbered.empty()) throw Error(input + ": directory holds no " + extension + " file");
    std::string list;
    for (const auto& [key, files] : by_pattern)
        list += (list.empty() ? "" : ", ") + key.first + "#" + key.second + " (" + std::to_string(files.size()) +
                " files)";
    for (const auto& path : unnumbered) list += (list.empty() ? "" : ", ") + fs::path(path).filename().string();
    throw Error(input + ": directory holds more than one sequence (" + list +
                "); give a pattern such as " + (by_pattern.empty() ? std::string("name_%04d") + extension
                                                                 : by_pattern.begin()->first.first + "%04d" +
                                                                       by_pattern.begin()->first.second));
}

}  // namespace

std::vector<NumberedFile> find_frame_files(const std::string& input, const std::string& extension) {
    if (input.empty()) throw Error("input path is empty");
    std::error_code ec;
    if (fs::is_directory(input, ec)) return scan_directory(input, extension);
    const fs::path path(input);
    NamePattern pattern;
    if (parse_pattern(input, path.filename().string(), pattern))
        return match_in_directory(input, path.parent_path(), pattern);
    if (!fs::is_regular_file(input, ec)) throw Error(input + ": no such file or directory");
    int number = 0;
    const std::string name = path.filename().string();
    if (!(name.size() > extension.size() && numbered_name(name, extension, pattern, number))) number = 0;
    return {{number, input}};
}

std::vector<int> missing_frame_numbers(const std::vector<NumberedFile>& files) {
    std::vector<int> missing;
    for (std::size_t i = 1; i < files.size(); ++i)
        for (int n = files[i - 1].number + 1; n < files[i].number; ++n) missing.push_back(n);
    return missing;
}

}  // namespace loopfield::io::detail
