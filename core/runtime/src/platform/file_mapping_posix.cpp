// The platform layer on POSIX systems (Linux, macOS): see file_mapping.hpp.
#include "file_mapping.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "loopfield/error.hpp"

namespace loopfield::platform {
namespace {

const std::uint8_t empty_file = 0;  // what an empty file's data() points at

}  // namespace

MappedFile MappedFile::open(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        throw FileError(path + ": cannot open: " + std::strerror(err), err);
    }
    struct stat st {};
    if (fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        throw FileError(path + ": cannot stat: " + std::strerror(err), err);
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        const int err = S_ISDIR(st.st_mode) ? EISDIR : EINVAL;
        throw FileError(path + ": cannot open: " + (S_ISDIR(st.st_mode) ? "is a directory" : "not a regular file"), err);
    }
    const std::size_t size = std::size_t(st.st_size);
    if (size == 0) {  // mmap refuses a length of 0
        ::close(fd);
        return MappedFile(nullptr, &empty_file, 0);
    }
    void* m = mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
        const int err = errno;
        ::close(fd);
        throw FileError(path + ": cannot map: " + std::strerror(err), err);
    }
    ::close(fd);  // the mapping keeps the file's pages
    return MappedFile(m, static_cast<const std::uint8_t*>(m), size);
}

void MappedFile::unmap(void* base, std::size_t size) noexcept {
    if (base) munmap(base, size);
}

std::filesystem::path fs_path(const std::string& path) { return std::filesystem::path(path); }

void flush_file(const std::string& file, const std::string& context) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw FileError(context + ": " + std::strerror(err), err);
    }
    ::close(fd);
}

void replace_file(const std::string& from, const std::string& to, const std::string& context) {
    if (std::rename(from.c_str(), to.c_str()) != 0) {
        const int err = errno;
        throw FileError(context + ": " + std::strerror(err), err);
    }
}

void flush_directory_of(const std::string& path) noexcept {
    try {
        const std::filesystem::path dir = std::filesystem::path(path).parent_path();
        const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
        if (fd >= 0) {  // best effort: some file systems do not sync directories
            ::fsync(fd);
            ::close(fd);
        }
    } catch (...) {  // out of memory for the directory's name: skip the flush, as a failed one
    }
}

void remove_file(const std::string& path) noexcept { std::remove(path.c_str()); }

}  // namespace loopfield::platform
