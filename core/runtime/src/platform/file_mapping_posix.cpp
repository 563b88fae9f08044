// The platform layer on POSIX systems (Linux, macOS): see file_mapping.hpp.
#include "file_mapping.hpp"
#include "temp_name.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <set>

#include "loopfield/error.hpp"

namespace loopfield::platform {
namespace {

const std::uint8_t empty_file = 0;  // what an empty file's data() points at


/// Reads `size` bytes of `fd` into fresh private pages (read-only once filled); nullptr and errno
/// on failure. EIO when the file ends early (it shrank since fstat).
void* read_into_memory(int fd, std::size_t size) {
    void* m = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) return nullptr;
    auto* p = static_cast<char*>(m);
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::pread(fd, p + done, size - done, off_t(done));
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n == 0 ? EIO : errno;
            munmap(m, size);
            errno = err;
            return nullptr;
        }
        done += std::size_t(n);
    }
    mprotect(m, size, PROT_READ);  // as a mapping would be; a failure here changes nothing read
    return m;
}

}  // namespace

MappedFile MappedFile::open(const std::string& path, LoadMode mode) {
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
    if (mode == LoadMode::read) {
        void* m = read_into_memory(fd, size);
        if (m == nullptr) {
            const int err = errno;
            ::close(fd);
            throw FileError(path + ": cannot read: " +
                                (err == EIO ? std::string("the file shrank while it was read") : std::strerror(err)),
                            err);
        }
        ::close(fd);
        return MappedFile(m, static_cast<const std::uint8_t*>(m), size);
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

// ---- PendingFile ----

namespace {

std::string directory_of(const std::string& path) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    return dir.empty() ? std::string(".") : dir.string();
}

[[noreturn]] void fail(const std::string& target, const std::string& what, int err) {
    throw FileError(target + ": " + what + ": " + std::strerror(err), err);
}

std::mutex temp_mutex;
std::set<std::string> live_temp_names;  // this process's named temporary files, never "stale"

/// "<dir>/<name>" as remove_stale_temp_files spells a file of `dir` ("./x" for a bare "x").
std::string live_key(const std::string& path) {
    return directory_of(path) + "/" + std::filesystem::path(path).filename().string();
}

/// Where flock is emulated with POSIX record locks (NFS), a process takes its own locks again:
/// the clean-up skips the names this process's writers hold.
void add_live(const std::string& name) {
    try {
        const std::lock_guard<std::mutex> lock(temp_mutex);
        live_temp_names.insert(live_key(name));
    } catch (...) {  // out of memory: the lock still guards the file where flock is real
    }
}

void drop_live(const std::string& name) noexcept {
    try {
        const std::lock_guard<std::mutex> lock(temp_mutex);
        live_temp_names.erase(live_key(name));
    } catch (...) {
    }
}

bool is_live(const std::string& path) {
    const std::lock_guard<std::mutex> lock(temp_mutex);
    return live_temp_names.count(path) > 0;
}

/// The stale temporary files of dead writers, removed once per directory and process (a
/// directory's listing is read at the first write into it, not at every frame of an export).
void clean_directory_once(const std::string& dir) {
    static std::set<std::string> done;
    {
        const std::lock_guard<std::mutex> lock(temp_mutex);
        if (!done.insert(dir).second) return;
    }
    remove_stale_temp_files(dir);
}

bool same_file(const struct stat& a, const struct stat& b) { return a.st_dev == b.st_dev && a.st_ino == b.st_ino; }

}  // namespace

PendingFile PendingFile::create_beside(const std::string& target) {
    PendingFile p;
    p.target_ = target;
    const std::string dir = directory_of(target);
    try {
        clean_directory_once(dir);
    } catch (...) {  // out of memory for the set of cleaned directories: the clean-up is best effort
    }
#if defined(O_TMPFILE) && !defined(LOOPFIELD_NO_O_TMPFILE)  // the latter: tests of the named fallback
    // An unnamed file in the target's directory (so the final rename stays on one file system).
    const int unnamed = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
    if (unnamed >= 0) {
        // commit() names it through /proc/self/fd; without /proc, use a named file instead.
        const std::string proc = "/proc/self/fd/" + std::to_string(unnamed);
        struct stat by_fd {}, by_proc {};
        if (::fstat(unnamed, &by_fd) == 0 && ::stat(proc.c_str(), &by_proc) == 0 && same_file(by_fd, by_proc)) {
            // Held for the instant the file has a name (commit); a file system without locks
            // (ENOLCK) makes no clean-up able to take it either, so the name is safe without.
            ::flock(unnamed, LOCK_EX);
            p.fd_ = unnamed;
            p.path_ = proc;
            return p;
        }
        ::close(unnamed);
    }
    // EOPNOTSUPP (a file system without O_TMPFILE), EISDIR/EINVAL (an old kernel), or a real error
    // that the named file below meets again and reports.
#endif
    for (int attempt = 0;; ++attempt) {
        const std::string name = temp_name_for(target, ::getpid());
        const int fd = ::open(name.c_str(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
        if (fd < 0) {
            const int err = errno;
            if (err == EEXIST && attempt < 8) continue;
            fail(target, "cannot create temporary file in " + dir, err);
        }
        // Locked, and still under its name: a clean-up in another process removes a file only while
        // holding its lock, so between the open and the flock it may have removed this one. (Where
        // the file system has no locks, no clean-up can take one either: the file is safe unlocked.)
        ::flock(fd, LOCK_EX);
        struct stat by_fd {}, by_name {};
        if (::fstat(fd, &by_fd) == 0 && ::stat(name.c_str(), &by_name) == 0 && same_file(by_fd, by_name)) {
            p.fd_ = fd;
            p.path_ = p.temp_name_ = name;
            add_live(name);
            return p;
        }
        ::close(fd);
        if (attempt >= 8) fail(target, "cannot create temporary file in " + dir, EAGAIN);
    }
}

PendingFile::PendingFile(PendingFile&& o) noexcept
    : target_(std::move(o.target_)),
      path_(std::move(o.path_)),
      temp_name_(std::move(o.temp_name_)),
      fd_(std::exchange(o.fd_, -1)),
      committed_(o.committed_) {}

PendingFile::~PendingFile() { discard(); }

void PendingFile::discard() noexcept {
    if (!committed_ && !temp_name_.empty()) ::unlink(temp_name_.c_str());  // before the lock goes
    if (!temp_name_.empty()) drop_live(temp_name_);
    temp_name_.clear();
    if (fd_ >= 0) ::close(fd_);  // an unnamed file is freed here
    fd_ = -1;
}

void PendingFile::write(const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd_, p, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail(target_, "cannot write", errno);
        }
        if (n == 0) fail(target_, "cannot write", EIO);
        p += n;
        size -= std::size_t(n);
    }
}

std::int64_t PendingFile::seek(std::int64_t offset, int whence, int& error) noexcept {
    const off_t r = ::lseek(fd_, off_t(offset), whence);
    error = r < 0 ? errno : 0;
    return r < 0 ? -1 : std::int64_t(r);
}

void PendingFile::commit() {
    if (::fsync(fd_) != 0) fail(target_, "cannot flush to disk", errno);
    if (temp_name_.empty()) {
        // Name the unnamed file beside the target, then move that name over the target: Linux has no
        // link that replaces a name, so the file has a name of its own only between these two calls.
        for (int attempt = 0;; ++attempt) {
            const std::string name = temp_name_for(target_, ::getpid());
            add_live(name);
            if (::linkat(AT_FDCWD, path_.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) {
                temp_name_ = name;
                break;
            }
            const int err = errno;
            drop_live(name);
            if (err == EEXIST && attempt < 8) continue;
            fail(target_, "cannot name temporary file", err);
        }
    }
    if (std::rename(temp_name_.c_str(), target_.c_str()) != 0)
        fail(target_, "cannot rename temporary file into place", errno);
    committed_ = true;
    drop_live(temp_name_);
    temp_name_.clear();
    flush_directory_of(target_);
    discard();
}

int remove_stale_temp_files(const std::string& dir) noexcept {
    int removed = 0;
    DIR* d = ::opendir(dir.c_str());
    if (!d) return 0;
    try {
        while (const dirent* e = ::readdir(d)) {
            const std::string name = e->d_name;
            if (!is_temp_file_name(name)) continue;
            const std::string path = dir + "/" + name;
            if (is_live(path)) continue;
            // Not following a link, not blocking on a FIFO; a live writer holds the lock.
            const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
            if (fd < 0) continue;
            struct stat by_fd {}, by_name {};
            if (::fstat(fd, &by_fd) == 0 && S_ISREG(by_fd.st_mode) && ::flock(fd, LOCK_EX | LOCK_NB) == 0 &&
                ::lstat(path.c_str(), &by_name) == 0 && same_file(by_fd, by_name) && ::unlink(path.c_str()) == 0)
                ++removed;
            ::close(fd);
        }
    } catch (...) {  // out of memory for a name: stop, as best effort allows
    }
    ::closedir(d);
    return removed;
}

}  // namespace loopfield::platform
