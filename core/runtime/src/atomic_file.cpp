#include "loopfield/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

#include "loopfield/error.hpp"
#include "platform/file_mapping.hpp"

namespace loopfield {

void write_file_atomically_to_path(const std::string& path, const std::function<void(const std::string&)>& write) {
    // A unique temporary name beside the target, so the final rename stays on one file system.
    std::random_device entropy;
    const std::string temp = path + ".tmp-" + std::to_string(entropy()) + std::to_string(entropy());
    try {
        write(temp);
        // Data and then the directory entry reach the disk, so a power loss after the rename
        // finds either the old file or the whole new one.
        platform::flush_file(temp, path + ": cannot flush " + temp + " to disk");
        platform::replace_file(temp, path, path + ": cannot rename temporary file into place");
        platform::flush_directory_of(path);
    } catch (...) {
        platform::remove_file(temp);
        throw;
    }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    write_file_atomically_to_path(path, [&](const std::string& temp) {
        std::ofstream out(platform::fs_path(temp), std::ios::binary | std::ios::trunc);
        if (!out) {
            const int err = errno;
            throw FileError(path + ": cannot create temporary file " + temp + ": " + std::strerror(err), err);
        }
        write(out);
        out.flush();
        if (!out) {
            const int err = errno;
            throw FileError(path + ": write failed: " + std::strerror(err), err);
        }
        out.close();
        if (!out) throw FileError(path + ": closing the temporary file failed", EIO);
    });
}

}  // namespace loopfield
