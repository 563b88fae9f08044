// loopfield runtime — the platform layer: the only place that calls the operating system's file
// API. One header, two implementations chosen by core/runtime/CMakeLists.txt:
// file_mapping_posix.cpp (Linux, macOS: open/fstat/mmap, fsync, rename) and file_mapping_win32.cpp
// (Windows: CreateFileW/MapViewOfFile, FlushFileBuffers, MoveFileExW).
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

/// A whole file mapped read-only into memory. Move-only; the mapping lives until the last owner is
/// destroyed (the file itself is closed as soon as it is mapped). An empty file maps to a valid
/// pointer to no bytes (size() 0), not to nullptr.
class MappedFile {
public:
    /// Maps `path`. Throws FileError "<path>: cannot open: <reason>" (missing, unreadable, a
    /// directory: "is a directory", EISDIR; a device or pipe: "not a regular file", EINVAL),
    /// "<path>: cannot stat: <reason>" or "<path>: cannot map: <reason>".
    static MappedFile open(const std::string& path);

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

}  // namespace loopfield::platform
