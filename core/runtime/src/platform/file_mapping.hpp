// loopfield runtime — the platform layer: the only place that calls the operating system's file
// API. One header, two implementations chosen by core/runtime/CMakeLists.txt:
// file_mapping_posix.cpp (Linux, macOS: open/fstat/mmap, O_TMPFILE/linkat, flock, fsync, rename)
// and file_mapping_win32.cpp (Windows: CreateFileW/MapViewOfFile, LockFileEx, FlushFileBuffers,
// MoveFileExW).
//
// Paths are UTF-8 std::string everywhere; on Windows they are converted to UTF-16 and passed to
// the W functions. Every failure is a loopfield::FileError whose message names the file and the
// system's reason and whose error_number() is an errno value (on Windows mapped from
// GetLastError, the Windows code kept in the message), so the C ABI (LF_ERROR_IO) and Python
// (OSError(errno, ...)) behave alike on every platform.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>

namespace loopfield::platform {

/// How MappedFile::open brings a file into memory.
enum class LoadMode {
    /// Maps the file: pages are read when first touched, and the file's later bytes show through.
    /// On POSIX a file truncated under its mapping ends the process with SIGBUS at the first touch
    /// of a page past the new end (docs/errors.md); Windows refuses to truncate a mapped file.
    map,
    /// Reads the whole file into private memory at open (on POSIX; on Windows, where a mapped file
    /// can neither shrink nor, with the share mode open() asks for, be written, it maps): nothing
    /// done to the file afterwards reaches the bytes.
    read,
};

/// A whole file mapped read-only into memory (or read into private pages, LoadMode::read).
/// Move-only; the mapping lives until the last owner is destroyed (the file itself is closed as
/// soon as it is mapped). An empty file maps to a valid pointer to no bytes (size() 0), not to
/// nullptr.
class MappedFile {
public:
    /// Maps `path` (or reads it, LoadMode::read). Throws FileError
    /// "<path>: cannot open: <reason>" (missing, unreadable, a directory: "is a directory", EISDIR;
    /// a device or pipe: "not a regular file", EINVAL), "<path>: cannot stat: <reason>",
    /// "<path>: cannot map: <reason>" or, reading, "<path>: cannot read: <reason>".
    static MappedFile open(const std::string& path, LoadMode mode = LoadMode::map);

    MappedFile() noexcept = default;
    MappedFile(MappedFile&& other) noexcept
        : base_(std::exchange(other.base_, nullptr)),
          data_(std::exchange(other.data_, nullptr)),
          size_(std::exchange(other.size_, 0)) {}
    MappedFile& operator=(MappedFile&& other) noexcept {
        if (this != &other) {
            unmap(base_, size_);
            base_ = std::exchange(other.base_, nullptr);
            data_ = std::exchange(other.data_, nullptr);
            size_ = std::exchange(other.size_, 0);
        }
        return *this;
    }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    ~MappedFile() { unmap(base_, size_); }

    const std::uint8_t* data() const noexcept { return data_; }
    std::size_t size() const noexcept { return size_; }

    /// Hands the mapping to the caller, who must pass it to unmap(); this object becomes empty.
    /// `base` is nullptr for an empty file (nothing to unmap).
    struct Released {
        void* base;
        std::size_t size;
    };
    Released release() noexcept {
        const Released r{base_, size_};
        base_ = nullptr;
        data_ = nullptr;
        size_ = 0;
        return r;
    }
    /// Unmaps what release() gave; nullptr is a no-op.
    static void unmap(void* base, std::size_t size) noexcept;

private:
    MappedFile(void* base, const std::uint8_t* data, std::size_t size) noexcept
        : base_(base), data_(data), size_(size) {}
    void* base_ = nullptr;  // the mapping, nullptr when the file is empty
    const std::uint8_t* data_ = nullptr;
    std::size_t size_ = 0;
};

// ---- Durable replace: write a temporary file, flush it, move it over the target. ----
// Each throws FileError "<context>: <reason>" with an errno-like code.

/// A path for std::fstream and std::filesystem that means the UTF-8 `path` on every platform
/// (on Windows std::string paths would be read in the ANSI code page).
std::filesystem::path fs_path(const std::string& path);

/// Flushes the data of the existing file `file` to the disk (fsync; FlushFileBuffers).
void flush_file(const std::string& file, const std::string& context);

/// Renames `from` to `to` in one step, replacing `to` if it exists (rename; MoveFileExW with
/// MOVEFILE_REPLACE_EXISTING | MOVEFILE_WRITE_THROUGH). Both in the same directory.
void replace_file(const std::string& from, const std::string& to, const std::string& context);

/// Flushes the directory entry of `path` (fsync on its directory), best effort: some file systems
/// do not sync directories. A no-op on Windows, where MOVEFILE_WRITE_THROUGH covers it.
void flush_directory_of(const std::string& path) noexcept;

/// Removes the file `path` if it can; errors are ignored (for clean-up after a failure).
void remove_file(const std::string& path) noexcept;

// ---- A new file written beside its target, moved over it when complete (atomic_file.hpp). ----

/// A file being written in the directory of `target`, which shows under `target` only when
/// commit() moves it there whole, in one step. Nothing a failure or a kill can interrupt leaves a
/// file behind under a name of its own:
///  - On Linux it is an unnamed O_TMPFILE file: a writer killed at any moment (SIGKILL, a crash,
///    a power loss) leaves nothing in the directory. commit() names it `<target>.tmp-<16 hex
///    digits>` (linkat through /proc/self/fd) and renames that over `target` at once, so the name
///    exists only between two system calls.
///  - Where there is no O_TMPFILE (macOS, Windows, a file system without it, no /proc), the file
///    is created under that temporary name and removed when the PendingFile is destroyed
///    uncommitted; a writer killed meanwhile leaves it.
/// Either way the writer holds a lock on the file while it lives (flock; LockFileEx on Windows,
/// which the system releases when the process dies), and the first PendingFile a process creates
/// in a directory removes the temporary files there whose lock it can take: those of dead writers
/// (remove_stale_temp_files). Not thread-safe; move-only.
///
/// Every failure is FileError "<target>: <what>: <reason>" with an errno value: "cannot create
/// temporary file in <dir>", "cannot write", "cannot flush to disk", "cannot rename temporary
/// file into place".
class PendingFile {
public:
    static PendingFile create_beside(const std::string& target);

    PendingFile(PendingFile&& other) noexcept;
    PendingFile& operator=(PendingFile&&) = delete;
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;
    /// Uncommitted: closes and discards the file (removes its temporary name if it has one).
    ~PendingFile();

    const std::string& target() const noexcept { return target_; }
    /// A name that opens this same file, for libraries that open their output themselves:
    /// "/proc/self/fd/<n>" for an unnamed file on Linux, else the temporary file's name.
    const std::string& path() const noexcept { return path_; }

    /// Appends all `size` bytes at the file's current position (write(2) until done; WriteFile).
    void write(const void* data, std::size_t size);
    /// Moves the file's position (for writers that seek back, as OpenEXR does); returns the new
    /// position, or -1 when the system refuses (errno-like code in `error`).
    std::int64_t seek(std::int64_t offset, int whence, int& error) noexcept;

    /// The data to the disk (fsync; FlushFileBuffers), the file under `target` in one step,
    /// replacing what was there, then the directory entry to the disk (best effort). After a
    /// failure the PendingFile is still uncommitted and its destructor cleans up.
    void commit();

private:
    PendingFile() = default;
    void discard() noexcept;

    std::string target_;
    std::string path_;       // what path() returns
    std::string temp_name_;  // the temporary name while the file has one, else empty
#ifdef _WIN32
    void* handle_ = nullptr;  // HANDLE; nullptr when closed
#else
    int fd_ = -1;
#endif
    bool committed_ = false;
};

/// True for the names PendingFile gives temporary files: "<anything>.tmp-" and 16 hex digits.
inline bool is_temp_file_name(const std::string& name) noexcept {
    const std::size_t digits = 16, tag = 5;  // ".tmp-"
    if (name.size() <= digits + tag) return false;
    const std::size_t at = name.size() - digits - tag;
    if (name.compare(at, tag, ".tmp-") != 0) return false;
    for (std::size_t i = name.size() - digits; i < name.size(); ++i) {
        const char c = name[i];
        if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
    }
    return true;
}

/// Removes, in `dir`, the temporary files (is_temp_file_name) whose writers died: those whose lock
/// can be taken. A live writer's file is locked and stays. Errors are ignored: best effort.
/// Returns how many it removed.
int remove_stale_temp_files(const std::string& dir) noexcept;

}  // namespace loopfield::platform
