#include "loopfield/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fcntl.h>
#include <unistd.h>

#include "loopfield/error.hpp"

namespace loopfield {
namespace {

// Data and then the directory entry reach the disk, so a power loss after the rename
// finds either the old file or the whole new one.
void sync_to_disk(const std::string& file, const std::string& what) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw FileError(what + ": cannot flush " + file + " to disk: " + std::strerror(err), err);
    }
    ::close(fd);
}

void sync_directory_of(const std::string& path) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {  // best effort: some file systems do not sync directories
        ::fsync(fd);
        ::close(fd);
    }
}

}  // namespace

void write_file_atomically_to_path(const std::string& path, const std::function<void(const std::string&)>& write) {
    // A unique temporary name beside the target, so the final rename stays on one file system.
    std::random_device entropy;
    const std::string temp = path + ".tmp-" + std::to_string(entropy()) + std::to_string(entropy());
    try {
        write(temp);
        sync_to_disk(temp, path);
        if (std::rename(temp.c_str(), path.c_str()) != 0) {
            const int err = errno;
            throw FileError(path + ": cannot rename temporary file into place: " + std::strerror(err), err);
        }
        sync_directory_of(path);
    } catch (...) {
        std::remove(temp.c_str());
        throw;
    }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    write_file_atomically_to_path(path, [&](const std::string& temp) {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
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
