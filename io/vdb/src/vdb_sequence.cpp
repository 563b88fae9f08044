// A looped VDB sequence in a directory, written all or nothing.
#include "loopfield/io/vdb.hpp"

#include <filesystem>
#include <system_error>

#include "loopfield/error.hpp"
#include "loopfield/io/frame_files.hpp"

namespace loopfield::io {

namespace fs = std::filesystem;

VdbSequenceWriter::VdbSequenceWriter(std::string directory, const Grid& grid, const VdbWriteOptions& options,
                                     std::string stem)
    : directory_(std::move(directory)), stem_(std::move(stem)), grid_(grid), options_(options) {
    if (directory_.empty()) throw Error("vdb sequence: the output directory is empty");
    grid_.validate();
    std::error_code ec;
    fs::path dir = fs::path(directory_).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();  // "loop/": the folder loop
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw Error(directory_ + ": is a file, not a directory for the looped VDB sequence");
    // Beside the directory, so that commit() renames within one file system; the directory itself
    // is made by commit(), so that an abandoned loop leaves none.
    const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
    for (fs::path p = parent; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) made_parents_.push_back(p.string());
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent.string() + ": cannot make the directory (" + ec.message() + ")");
    for (int i = 0; staging_.empty(); ++i) {
        const fs::path candidate = parent / ("." + dir.filename().string() + ".partial-" + std::to_string(i));
        if (fs::create_directory(candidate, ec)) staging_ = candidate.string();
        else if (ec || i > 1000) throw Error(candidate.string() + ": cannot make the staging directory (" + ec.message() + ")");
    }
}

VdbSequenceWriter::~VdbSequenceWriter() {
    std::error_code ec;
    if (!staging_.empty()) fs::remove_all(staging_, ec);  // nothing useful to do when this fails
    if (!committed_)
        for (const std::string& p : made_parents_) fs::remove(p, ec);  // only while empty
}

void VdbSequenceWriter::add(int t, const Frame& velocity, const std::vector<std::string>& names,
                            const std::vector<const ScalarFrame*>& scalars) {
    if (committed_) throw Error(directory_ + ": frame " + std::to_string(t) + " added after the sequence was committed");
    if (t != int(names_.size()))
        throw Error(directory_ + ": frame " + std::to_string(t) + " added; the next is " + std::to_string(names_.size()));
    if (names.size() != scalars.size())
        throw Error(directory_ + ": " + std::to_string(names.size()) + " channel names for " +
                    std::to_string(scalars.size()) + " channels");
    std::vector<VdbScalarGrid> grids;
    for (std::size_t c = 0; c < names.size(); ++c) grids.push_back({names[c], scalars[c]});
    VdbWriteOptions o = options_;
    o.frame_index = t;
    const std::string name = fs::path(frame_file_name(stem_ + ".%04d.vdb", t)).filename().string();
    write_vdb_frame((fs::path(staging_) / name).string(), grid_, velocity, o, grids);
    names_.push_back(name);
}

std::vector<std::string> VdbSequenceWriter::commit() {
    if (committed_) throw Error(directory_ + ": the sequence is already committed");
    std::error_code ec;
    fs::create_directories(directory_, ec);
    if (ec) throw Error(directory_ + ": cannot make the directory (" + ec.message() + ")");
    std::vector<std::string> paths;
    for (const std::string& name : names_) {  // a frame of the same name is replaced
        const fs::path to = fs::path(directory_) / name;
        fs::rename(fs::path(staging_) / name, to, ec);
        if (ec) throw Error(to.string() + ": cannot move the frame into place (" + ec.message() + ")");
        paths.push_back(to.string());
    }
    committed_ = true;
    remove_frames_from(directory_, stem_, "vdb", static_cast<long long>(names_.size()));  // an earlier, longer loop's
    return paths;
}

}  // namespace loopfield::io
