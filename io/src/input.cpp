#include "loopfield/io/input.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <mutex>
#include <set>
#include <utility>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"
#include "loopfield/io/exr.hpp"
#include "loopfield/io/file_source.hpp"
#include "loopfield/io/frame_files.hpp"
#include "loopfield/io/npy.hpp"

namespace loopfield::io {
namespace {

struct Registry {
    std::mutex mutex;
    std::vector<std::pair<std::string, InputOpener>> openers;  // in the order added

    Registry() {
        openers.emplace_back("npy", [](const std::string& path, const InputOptions& o) {
            return OpenedInput{std::make_unique<NpyFrameSource>(path, o.placement, o.fps), {}, {}};
        });
        openers.emplace_back("exr", [](const std::string& path, const InputOptions& o) {
            ExrReadOptions exr;
            exr.tiles_x = o.exr_tiles_x;
            exr.slices = o.exr_slices;
            exr.placement = o.placement;
            exr.fps = o.fps;
            return OpenedInput{open_exr_sequence(path, exr), {}, {}};
        });
        openers.emplace_back("vf", [](const std::string& path, const InputOptions& o) {
            return OpenedInput{open_vf_sequence(path, o.placement, o.fps), {}, {}};
        });
        openers.emplace_back("fga", [](const std::string& path, const InputOptions& o) {
            return OpenedInput{open_fga_sequence(path, o.fps), {}, {}};
        });
        openers.emplace_back("lfld", [](const std::string& path, const InputOptions&) {  // a baked loop, decoded
            return OpenedInput{std::make_unique<FieldFrameSource>(Field::open(path)), {}, {}};
        });
    }
};

Registry& registry() {
    static Registry r;
    return r;
}

std::string lower(std::string text) {
    for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
    return text;
}

}  // namespace

void add_input_format(const std::string& format, InputOpener opener) {
    if (format.empty() || !opener) throw Error("input formats: a format needs a name and an opener");
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    const std::string name = lower(format);
    for (auto& [known, existing] : r.openers)
        if (known == name) {
            existing = std::move(opener);
            return;
        }
    r.openers.emplace_back(name, std::move(opener));
}

std::vector<std::string> input_formats() {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<std::string> names;
    for (const auto& entry : r.openers) names.push_back(entry.first);
    return names;
}

std::string input_formats_text() {
    std::string s;
    for (const std::string& f : input_formats()) s += (s.empty() ? "" : ", ") + f;
    return s;
}

std::string input_format(const std::string& path, const InputOptions& options) {
    if (!options.format.empty()) return lower(options.format);
    std::error_code ec;
    if (!std::filesystem::is_directory(path, ec)) return lower_extension(path);
    const std::vector<std::string> known = input_formats();
    std::set<std::string> found;
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        const std::string ext = lower_extension(entry.path().string());
        // One .npy or .lfld holds a whole sequence: a directory of them is not one input.
        if (ext != "npy" && ext != "lfld" && std::find(known.begin(), known.end(), ext) != known.end())
            found.insert(ext);
    }
    if (found.size() == 1) return *found.begin();
    throw Error(path + ": directory holds " + (found.empty() ? "no frame files" : "several kinds of frame files") +
                "; state the input format (" + input_formats_text() + ")");
}

OpenedInput open_input(const std::string& path, const InputOptions& options) {
    const std::string format = input_format(path, options);
    InputOpener opener;
    {
        Registry& r = registry();
        const std::lock_guard<std::mutex> lock(r.mutex);
        for (const auto& [name, o] : r.openers)
            if (name == format) opener = o;
    }
    if (!opener)
        throw Error(path + ": unknown input format '" + format + "' (supported: " + input_formats_text() + ")");
    return opener(path, options);
}

std::vector<std::unique_ptr<ScalarSource>> open_channels(const OpenedInput& input, const std::string& path,
                                                         const std::vector<std::string>& names) {
    std::vector<std::unique_ptr<ScalarSource>> channels;
    if (names.empty()) return channels;
    if (!input.open_channel)
        throw Error(path + ": this input carries no scalar grids to loop (channels are read from VDB caches)");
    for (std::size_t i = 0; i < names.size(); ++i) {
        if (names[i].empty()) throw Error(path + ": channel " + std::to_string(i + 1) + " has an empty name");
        if (std::find(names.begin(), names.begin() + std::ptrdiff_t(i), names[i]) != names.begin() + std::ptrdiff_t(i))
            throw Error(path + ": channel '" + names[i] + "' is named twice");
        channels.push_back(input.open_channel(names[i]));
    }
    return channels;
}

Sequence load_input(const std::string& path, const InputOptions& options, std::string* report) {
    if (input_format(path, options) == "npy") {  // already whole in memory: no copy
        if (report) report->clear();
        return read_npy(path, options.placement, options.fps);
    }
    OpenedInput in = open_input(path, options);
    if (report) *report = in.report;
    return read_all(*in.source);
}

}  // namespace loopfield::io
