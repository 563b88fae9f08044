// The platform layer on Windows: see file_mapping.hpp. UTF-8 paths become UTF-16 for the W
// functions; a failure's GetLastError becomes the message (FormatMessageW, in UTF-8, with the
// Windows code) and an errno value for FileError (as the C runtime maps them, so Python raises
// FileNotFoundError for a missing file, PermissionError for a refused one).
#include "file_mapping.hpp"
#include "temp_name.hpp"

#ifndef WIN32_LEAN_AND_MEAN
#define WIN32_LEAN_AND_MEAN
#endif
#ifndef NOMINMAX
#define NOMINMAX
#endif
#include <windows.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <mutex>
#include <set>

#include "loopfield/error.hpp"

namespace loopfield::platform {
namespace {

const std::uint8_t empty_file = 0;  // what an empty file's data() points at


/// UTF-8 to UTF-16; false when `s` is not valid UTF-8.
bool widen(const std::string& s, std::wstring& out) {
    out.clear();
    if (s.empty()) return true;
    if (s.size() > std::size_t(std::numeric_limits<int>::max())) return false;
    const int n = MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s.data(), int(s.size()), nullptr, 0);
    if (n <= 0) return false;
    out.resize(std::size_t(n));
    return MultiByteToWideChar(CP_UTF8, MB_ERR_INVALID_CHARS, s.data(), int(s.size()), &out[0], n) == n;
}

std::string narrow(const wchar_t* s, int length) {
    if (length <= 0) return {};
    const int n = WideCharToMultiByte(CP_UTF8, 0, s, length, nullptr, 0, nullptr, nullptr);
    if (n <= 0) return {};
    std::string out(std::size_t(n), '\0');
    WideCharToMultiByte(CP_UTF8, 0, s, length, &out[0], n, nullptr, nullptr);
    return out;
}

/// The system's text for `code`, in UTF-8, without the trailing period and line break, followed
/// by the code: "The system cannot find the file specified (Windows error 2)".
std::string system_message(DWORD code) {
    wchar_t* buffer = nullptr;
    const DWORD length = FormatMessageW(
        FORMAT_MESSAGE_ALLOCATE_BUFFER | FORMAT_MESSAGE_FROM_SYSTEM | FORMAT_MESSAGE_IGNORE_INSERTS, nullptr, code,
        MAKELANGID(LANG_NEUTRAL, SUBLANG_DEFAULT), reinterpret_cast<wchar_t*>(&buffer), 0, nullptr);
    std::string text;
    if (length > 0 && buffer != nullptr) text = narrow(buffer, int(length));
    if (buffer != nullptr) LocalFree(buffer);
    while (!text.empty() && (text.back() == '\r' || text.back() == '\n' || text.back() == ' ' || text.back() == '.'))
        text.pop_back();
    const std::string number = "Windows error " + std::to_string(code);
    return text.empty() ? number : text + " (" + number + ")";
}

/// GetLastError as errno, after the C runtime's table (_dosmaperr), for FileError::error_number.
int errno_from(DWORD code) {
    switch (code) {
        case ERROR_FILE_NOT_FOUND:
        case ERROR_PATH_NOT_FOUND:
        case ERROR_INVALID_DRIVE:
        case ERROR_BAD_NETPATH:
        case ERROR_BAD_NET_NAME:
        case ERROR_BAD_PATHNAME: return ENOENT;
        case ERROR_FILENAME_EXCED_RANGE: return ENAMETOOLONG;
        case ERROR_ACCESS_DENIED:
        case ERROR_SHARING_VIOLATION:
        case ERROR_LOCK_VIOLATION:
        case ERROR_NETWORK_ACCESS_DENIED:
        case ERROR_WRITE_PROTECT:
        case ERROR_CURRENT_DIRECTORY:
        case ERROR_DELETE_PENDING: return EACCES;
        case ERROR_USER_MAPPED_FILE: return EBUSY;
        case ERROR_TOO_MANY_OPEN_FILES: return EMFILE;
        case ERROR_NOT_ENOUGH_MEMORY:
        case ERROR_OUTOFMEMORY:
        case ERROR_COMMITMENT_LIMIT:
        case ERROR_NOT_ENOUGH_QUOTA: return ENOMEM;
        case ERROR_HANDLE_DISK_FULL:
        case ERROR_DISK_FULL: return ENOSPC;
        case ERROR_FILE_EXISTS:
        case ERROR_ALREADY_EXISTS: return EEXIST;
        case ERROR_NOT_SAME_DEVICE: return EXDEV;
        case ERROR_DIR_NOT_EMPTY: return ENOTEMPTY;
        case ERROR_DIRECTORY: return ENOTDIR;
        case ERROR_INVALID_HANDLE: return EBADF;
        case ERROR_INVALID_PARAMETER:
        case ERROR_INVALID_NAME:
        case ERROR_FILE_INVALID: return EINVAL;
        default: return EIO;
    }
}

[[noreturn]] void fail(const std::string& context, DWORD code) {
    throw FileError(context + ": " + system_message(code), errno_from(code));
}

[[noreturn]] void fail_not_utf8(const std::string& context) {
    throw FileError(context + ": the path is not valid UTF-8", EILSEQ);
}

std::wstring wide_path(const std::string& path, const std::string& context) {
    std::wstring w;
    if (!widen(path, w)) fail_not_utf8(context);
    return w;
}

/// Closes a handle when it goes out of scope.
struct Handle {
    HANDLE h;
    ~Handle() {
        if (h != nullptr && h != INVALID_HANDLE_VALUE) CloseHandle(h);
    }
};

}  // namespace

// LoadMode::read maps as well: Windows refuses to truncate a file that has a mapped view, and the
// share mode below lets no one open it for writing, so the mapped bytes cannot change.
MappedFile MappedFile::open(const std::string& path, LoadMode) {
    const std::wstring w = wide_path(path, path + ": cannot open");
    // Others may read the file, and rename or delete it (as a mapped file can be on POSIX), but
    // not write to it: a Field's bytes must not change under it.
    Handle file{CreateFileW(w.c_str(), GENERIC_READ, FILE_SHARE_READ | FILE_SHARE_DELETE, nullptr, OPEN_EXISTING,
                            FILE_ATTRIBUTE_NORMAL, nullptr)};
    if (file.h == INVALID_HANDLE_VALUE) {
        const DWORD err = GetLastError();
        // A directory does not open without FILE_FLAG_BACKUP_SEMANTICS: say so as POSIX does.
        const DWORD attributes = GetFileAttributesW(w.c_str());
        if (attributes != INVALID_FILE_ATTRIBUTES && (attributes & FILE_ATTRIBUTE_DIRECTORY))
            throw FileError(path + ": cannot open: is a directory", EISDIR);
        fail(path + ": cannot open", err);
    }
    if (GetFileType(file.h) != FILE_TYPE_DISK) throw FileError(path + ": cannot open: not a regular file", EINVAL);
    LARGE_INTEGER size{};
    if (!GetFileSizeEx(file.h, &size)) fail(path + ": cannot stat", GetLastError());
    if (std::uint64_t(size.QuadPart) > std::uint64_t(std::numeric_limits<std::size_t>::max()))
        throw FileError(path + ": cannot map: the file is larger than the address space", EFBIG);
    if (size.QuadPart == 0) return MappedFile(nullptr, &empty_file, 0);  // a mapping of 0 bytes is refused
    Handle mapping{CreateFileMappingW(file.h, nullptr, PAGE_READONLY, 0, 0, nullptr)};
    if (mapping.h == nullptr) fail(path + ": cannot map", GetLastError());
    void* view = MapViewOfFile(mapping.h, FILE_MAP_READ, 0, 0, 0);
    if (view == nullptr) fail(path + ": cannot map", GetLastError());
    // Both handles close here; the view keeps the file's pages.
    return MappedFile(view, static_cast<const std::uint8_t*>(view), std::size_t(size.QuadPart));
}

void MappedFile::unmap(void* base, std::size_t) noexcept {
    if (base) UnmapViewOfFile(base);
}

std::filesystem::path fs_path(const std::string& path) { return std::filesystem::path(wide_path(path, path)); }

void flush_file(const std::string& file, const std::string& context) {
    const std::wstring w = wide_path(file, context);
    // FlushFileBuffers needs write access.
    Handle h{CreateFileW(w.c_str(), GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, nullptr,
                         OPEN_EXISTING, FILE_ATTRIBUTE_NORMAL, nullptr)};
    if (h.h == INVALID_HANDLE_VALUE) fail(context, GetLastError());
    if (!FlushFileBuffers(h.h)) fail(context, GetLastError());
}

void replace_file(const std::string& from, const std::string& to, const std::string& context) {
    const std::wstring wfrom = wide_path(from, context), wto = wide_path(to, context);
    // std::rename fails on Windows when `to` exists; MOVEFILE_WRITE_THROUGH returns only once the
    // move is on the disk, which takes the place of the POSIX directory sync.
    if (!MoveFileExW(wfrom.c_str(), wto.c_str(), MOVEFILE_REPLACE_EXISTING | MOVEFILE_WRITE_THROUGH))
        fail(context, GetLastError());
}

void flush_directory_of(const std::string&) noexcept {}

void remove_file(const std::string& path) noexcept {
    try {
        std::wstring w;
        if (widen(path, w)) DeleteFileW(w.c_str());
    } catch (...) {  // out of memory for the wide name: the file stays, as after a failed delete
    }
}

// ---- PendingFile: a named temporary file, locked while its writer lives ----

namespace {

// The byte range a writer locks (LockFileEx) to say it is alive: far past any data, so the lock
// (mandatory on Windows) never stands in the way of a read or write of the file's bytes.
constexpr DWORD lock_offset_high = 0x40000000u;

bool lock_alive_range(HANDLE h, bool wait) {
    OVERLAPPED at{};
    at.OffsetHigh = lock_offset_high;
    const DWORD flags = LOCKFILE_EXCLUSIVE_LOCK | (wait ? 0 : LOCKFILE_FAIL_IMMEDIATELY);
    return LockFileEx(h, flags, 0, 1, 0, &at) != 0;
}

std::string directory_of(const std::string& path) {
    const std::size_t slash = path.find_last_of("/\\");
    if (slash == std::string::npos) return ".";
    if (slash == 0) return path.substr(0, 1);
    return path.substr(0, slash);
}


void clean_directory_once(const std::string& dir) {
    static std::mutex mutex;
    static std::set<std::string> done;
    {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!done.insert(dir).second) return;
    }
    remove_stale_temp_files(dir);
}

}  // namespace

PendingFile PendingFile::create_beside(const std::string& target) {
    PendingFile p;
    p.target_ = target;
    const std::string dir = directory_of(target);
    try {
        clean_directory_once(dir);
    } catch (...) {  // out of memory for the set of cleaned directories: the clean-up is best effort
    }
    const std::string context = target + ": cannot create temporary file in " + dir;
    for (int attempt = 0;; ++attempt) {
        const std::string name = temp_name_for(target, GetCurrentProcessId());
        const std::wstring w = wide_path(name, context);
        // Shared for reading, writing (a library may open it by name) and deleting (the rename in
        // commit() while this handle is open).
        HANDLE h = CreateFileW(w.c_str(), GENERIC_READ | GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE,
                               nullptr, CREATE_NEW, FILE_ATTRIBUTE_NORMAL, nullptr);
        if (h == INVALID_HANDLE_VALUE) {
            const DWORD err = GetLastError();
            if ((err == ERROR_FILE_EXISTS || err == ERROR_ALREADY_EXISTS) && attempt < 8) continue;
            fail(context, err);
        }
        lock_alive_range(h, true);  // best effort: without it a clean-up cannot lock the file either
        p.handle_ = h;
        p.path_ = p.temp_name_ = name;
        return p;
    }
}

PendingFile::PendingFile(PendingFile&& o) noexcept
    : target_(std::move(o.target_)),
      path_(std::move(o.path_)),
      temp_name_(std::move(o.temp_name_)),
      handle_(std::exchange(o.handle_, nullptr)),
      committed_(o.committed_) {}

PendingFile::~PendingFile() { discard(); }

void PendingFile::discard() noexcept {
    if (!committed_ && !temp_name_.empty()) remove_file(temp_name_);  // while still locked
    temp_name_.clear();
    if (handle_ != nullptr) CloseHandle(static_cast<HANDLE>(handle_));
    handle_ = nullptr;
}

void PendingFile::write(const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const DWORD chunk = DWORD(size < (std::size_t(1) << 30) ? size : (std::size_t(1) << 30));
        DWORD written = 0;
        if (!WriteFile(static_cast<HANDLE>(handle_), p, chunk, &written, nullptr)) fail(target_ + ": cannot write", GetLastError());
        if (written == 0) fail(target_ + ": cannot write", ERROR_WRITE_FAULT);
        p += written;
        size -= written;
    }
}

std::int64_t PendingFile::seek(std::int64_t offset, int whence, int& error) noexcept {
    LARGE_INTEGER distance{}, at{};
    distance.QuadPart = offset;
    const DWORD method = whence == SEEK_SET ? FILE_BEGIN : whence == SEEK_CUR ? FILE_CURRENT : FILE_END;
    if (!SetFilePointerEx(static_cast<HANDLE>(handle_), distance, &at, method)) {
        error = errno_from(GetLastError());
        return -1;
    }
    error = 0;
    return std::int64_t(at.QuadPart);
}

void PendingFile::commit() {
    if (!FlushFileBuffers(static_cast<HANDLE>(handle_))) fail(target_ + ": cannot flush to disk", GetLastError());
    replace_file(temp_name_, target_, target_ + ": cannot rename temporary file into place");
    committed_ = true;
    temp_name_.clear();
    discard();
}

int remove_stale_temp_files(const std::string& dir) noexcept {
    int removed = 0;
    try {
        std::wstring wdir;
        if (!widen(dir + "\\*.tmp-*", wdir)) return 0;
        WIN32_FIND_DATAW found{};
        HANDLE search = FindFirstFileW(wdir.c_str(), &found);
        if (search == INVALID_HANDLE_VALUE) return 0;
        do {
            if (found.dwFileAttributes & FILE_ATTRIBUTE_DIRECTORY) continue;
            const std::string name = narrow(found.cFileName, int(wcslen(found.cFileName)));
            if (!is_temp_file_name(name)) continue;
            const std::string path = dir + "\\" + name;
            std::wstring w;
            if (!widen(path, w)) continue;
            Handle h{CreateFileW(w.c_str(), GENERIC_READ | DELETE, FILE_SHARE_READ | FILE_SHARE_WRITE | FILE_SHARE_DELETE, nullptr,
                                 OPEN_EXISTING, FILE_ATTRIBUTE_NORMAL, nullptr)};
            if (h.h == INVALID_HANDLE_VALUE || !lock_alive_range(h.h, false)) continue;  // a live writer's
            // Marked for deletion while locked; the name goes when this handle closes.
            FILE_DISPOSITION_INFO dispose{};
            dispose.DeleteFile = TRUE;
            if (SetFileInformationByHandle(h.h, FileDispositionInfo, &dispose, sizeof dispose)) ++removed;
        } while (FindNextFileW(search, &found));
        FindClose(search);
    } catch (...) {  // out of memory for a name: stop, as best effort allows
    }
    return removed;
}

}  // namespace loopfield::platform
