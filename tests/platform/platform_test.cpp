// The runtime's platform layer (core/runtime/src/platform/file_mapping.hpp) and the atomic file
// writer on top of it, with no third-party test framework, so the same program builds natively
// and for Windows (scripts/windows_check.sh runs it under wine).
//
//   platform_test [work-dir]     work-dir defaults to a fresh folder in the system's temp folder
//
// Prints one line per check and "N checks, M failed"; exits 1 when any failed.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "platform/file_mapping.hpp"

namespace fs = std::filesystem;
using loopfield::FileError;
using loopfield::platform::MappedFile;
namespace platform = loopfield::platform;

namespace {

int checks = 0, failures = 0;

void check(bool ok, const std::string& what) {
    ++checks;
    if (!ok) ++failures;
    std::cout << (ok ? "ok    " : "FAIL  ") << what << std::endl;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

/// Runs f, expecting FileError whose message contains every part and whose code is `code`.
void check_file_error(const std::string& what, const std::function<void()>& f, const std::vector<std::string>& parts,
                      int code) {
    try {
        f();
        check(false, what + ": no FileError thrown");
    } catch (const FileError& e) {
        bool ok = e.error_number() == code;
        for (const std::string& p : parts) ok = ok && contains(e.what(), p);
        check(ok, what + ": FileError \"" + e.what() + "\", error_number " + std::to_string(e.error_number()) +
                      " (want " + std::to_string(code) + ")");
    } catch (const std::exception& e) {
        check(false, what + ": wrong exception: " + e.what());
    }
}

// Plain file helpers, through the platform's idea of a UTF-8 path.
void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(platform::fs_path(path), std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    if (!out) throw std::runtime_error("test: cannot write " + path);
}

std::string mapped_bytes(const std::string& path) {
    const MappedFile m = MappedFile::open(path);
    return std::string(reinterpret_cast<const char*>(m.data()), m.size());
}

/// The names in `dir`, in UTF-8.
std::vector<std::string> names_in(const std::string& dir) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(platform::fs_path(dir)))
        names.push_back(e.path().filename().u8string());
    return names;
}

bool no_temp_files(const std::string& dir) {
    for (const std::string& n : names_in(dir))
        if (contains(n, ".tmp-")) {
            std::cout << "      left behind: " << n << std::endl;
            return false;
        }
    return true;
}

void write_atomically(const std::string& path, const std::string& bytes) {
    loopfield::write_file_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), std::streamsize(bytes.size())); });
}

void run(const std::string& dir) {
    // A file's bytes, all 256 values and more than a page.
    std::string bytes;
    for (int i = 0; i < 10000; ++i) bytes.push_back(char((i * 7 + i / 256) & 0xff));
    const std::string plain = dir + "/plain.bin";
    write_bytes(plain, bytes);
    {
        MappedFile m = MappedFile::open(plain);
        check(m.size() == bytes.size(), "map: size " + std::to_string(m.size()));
        check(m.data() != nullptr && std::memcmp(m.data(), bytes.data(), bytes.size()) == 0, "map: bytes match");
        MappedFile moved(std::move(m));
        check(m.data() == nullptr && m.size() == 0 && moved.size() == bytes.size(), "map: move leaves the source empty");
        MappedFile assigned;
        assigned = std::move(moved);
        check(assigned.size() == bytes.size() && assigned.data()[9999] == std::uint8_t(bytes[9999]), "map: move assignment");
        const std::uint8_t* data = assigned.data();
        const MappedFile::Released r = assigned.release();
        check(r.base != nullptr && r.size == bytes.size() && assigned.data() == nullptr, "map: release");
        check(data[0] == std::uint8_t(bytes[0]), "map: released bytes stay readable");
        MappedFile::unmap(r.base, r.size);
        MappedFile::unmap(nullptr, 0);
    }

    // An empty file: a valid pointer to no bytes, as mmap would refuse a length of 0.
    const std::string empty = dir + "/empty.bin";
    write_bytes(empty, "");
    {
        const MappedFile m = MappedFile::open(empty);
        check(m.size() == 0 && m.data() != nullptr, "empty file: size 0, data not null");
    }

    // A missing file, a directory.
    const std::string missing = dir + "/absent.lfld";
    check_file_error("missing file", [&] { MappedFile::open(missing); }, {missing, "cannot open"}, ENOENT);
    check_file_error("directory", [&] { MappedFile::open(dir); }, {dir, "cannot open: is a directory"}, EISDIR);
    check_file_error("flush of a missing file", [&] { platform::flush_file(missing, "ctx: cannot flush"); },
                     {"ctx: cannot flush: "}, ENOENT);
    check_file_error("replace from a missing file",
                     [&] { platform::replace_file(missing, dir + "/target.bin", "ctx: cannot rename"); },
                     {"ctx: cannot rename: "}, ENOENT);
    check(!fs::exists(platform::fs_path(dir + "/target.bin")), "replace from a missing file creates no target");

    // The replace primitives: a new file over an existing one.
    const std::string target = dir + "/target.bin", temp = dir + "/target.bin.tmp-1";
    write_bytes(target, "old");
    write_bytes(temp, "new contents");
    platform::flush_file(temp, "flush");
    platform::replace_file(temp, target, "replace");
    platform::flush_directory_of(target);
    check(mapped_bytes(target) == "new contents", "replace_file over an existing target");
    check(!fs::exists(platform::fs_path(temp)), "replace_file: the source name is gone");
    write_bytes(temp, "x");
    platform::remove_file(temp);
    platform::remove_file(temp);  // a second time: nothing to remove, no error
    check(!fs::exists(platform::fs_path(temp)), "remove_file");

    // A UTF-8 name that is not ASCII, written atomically (new, then over itself) and mapped back.
    const std::string name = "v\xC3\xA9locit\xC3\xA9-\xE6\xB5\x81.bin";  // "vélocité-流.bin"
    const std::string unicode = dir + "/" + name;
    write_atomically(unicode, "first");
    check(mapped_bytes(unicode) == "first", "UTF-8 name: written and mapped");
    write_atomically(unicode, bytes);
    check(mapped_bytes(unicode) == bytes, "UTF-8 name: replaced over the existing file and mapped");
    bool listed = false;
    for (const std::string& n : names_in(dir)) listed = listed || n == name;
    check(listed, "UTF-8 name: the directory lists it under its own name");
    check_file_error("UTF-8 name: missing", [&] { MappedFile::open(dir + "/" + name + ".absent"); },
                     {name + ".absent", "cannot open"}, ENOENT);

    // A failed write leaves the old file and no temporary file.
    try {
        loopfield::write_file_atomically(unicode, [](std::ostream& out) {
            out << "partial";
            throw std::runtime_error("writer gave up");
        });
        check(false, "failed write: the writer's exception propagates");
    } catch (const std::runtime_error& e) {
        check(std::string(e.what()) == "writer gave up", "failed write: the writer's exception propagates");
    }
    check(mapped_bytes(unicode) == bytes, "failed write: the old file is unchanged");

    // Into a folder that does not exist: FileError naming the target, nothing left behind.
    check_file_error("write into a missing folder", [&] { write_atomically(dir + "/no/such/dir/f.bin", "x"); },
                     {dir + "/no/such/dir/f.bin", "cannot create temporary file"}, ENOENT);

    // Replacing a file that is mapped: POSIX keeps the old pages for the mapping. Windows refuses
    // to replace a file with a mapped view (FileError, EACCES): the caller must close it first.
    {
        write_atomically(target, "mapped");
        const MappedFile m = MappedFile::open(target);
        try {
            write_atomically(target, "replaced");
            check(std::string(reinterpret_cast<const char*>(m.data()), m.size()) == "mapped",
                  "replace while mapped: the mapping keeps the old bytes");
            check(mapped_bytes(target) == "replaced", "replace while mapped: the name has the new bytes");
        } catch (const FileError& e) {
#ifdef _WIN32
            check(e.error_number() == EACCES && contains(e.what(), "cannot rename temporary file into place"),
                  std::string("replace while mapped: refused (Windows): ") + e.what());
            check(std::string(reinterpret_cast<const char*>(m.data()), m.size()) == "mapped",
                  "replace while mapped: the mapping keeps the old bytes");
#else
            check(false, std::string("replace while mapped: ") + e.what());
#endif
        }
    }
    check(no_temp_files(dir), "no temporary files left behind");

#ifdef _WIN32
    // Not UTF-8: refused, not read in some code page.
    check_file_error("invalid UTF-8 path", [&] { MappedFile::open(dir + "/bad\xFF.bin"); }, {"not valid UTF-8"}, EILSEQ);
#endif
}

}  // namespace

int main(int argc, char** argv) {
    std::string dir;
    bool made = false;
    try {
        if (argc > 1) {
            dir = argv[1];
        } else {
            std::random_device entropy;
            dir = (fs::temp_directory_path() / ("loopfield-platform-test-" + std::to_string(entropy()))).u8string();
            made = true;
        }
        fs::remove_all(platform::fs_path(dir));
        fs::create_directories(platform::fs_path(dir));
        std::cout << "platform test in " << dir << std::endl;
        run(dir);
    } catch (const std::exception& e) {
        check(false, std::string("unexpected exception: ") + e.what());
    }
    if (made) {
        std::error_code ignored;
        fs::remove_all(platform::fs_path(dir), ignored);
    }
    std::cout << checks << " checks, " << failures << " failed" << std::endl;
    return failures == 0 ? 0 : 1;
}
