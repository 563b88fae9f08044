// The atomic writer's platform layer (PendingFile, remove_stale_temp_files in
// core/runtime/src/platform/file_mapping.hpp) on its own, built twice by tests/faults/CMakeLists.txt:
// as the runtime builds it (Linux: unnamed O_TMPFILE files) and with -DLOOPFIELD_NO_O_TMPFILE (the
// named temporary files of macOS, Windows and file systems without O_TMPFILE), so both paths run here.
//
//   pending_file_test WORK_DIR
//
// Prints one line per check and "N checks, M failed"; exits 1 when any failed.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "loopfield/atomic_file.hpp"
#include "loopfield/error.hpp"
#include "platform/file_mapping.hpp"

namespace fs = std::filesystem;
namespace platform = loopfield::platform;
using loopfield::FileError;

namespace {

int checks = 0, failures = 0;

void check(bool ok, const std::string& what) {
    ++checks;
    if (!ok) ++failures;
    std::cout << (ok ? "ok    " : "FAIL  ") << what << std::endl;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string read(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_plain(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
}

std::vector<std::string> temp_files(const std::string& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir))
        if (contains(e.path().filename().string(), ".tmp-")) found.push_back(e.path().filename().string());
    return found;
}

#ifdef LOOPFIELD_NO_O_TMPFILE
constexpr bool unnamed = false;
#else
constexpr bool unnamed = true;
#endif

void run(const std::string& dir) {
    std::cout << "pending file test in " << dir << (unnamed ? " (O_TMPFILE)" : " (named temporary files)") << std::endl;
    const std::string target = dir + "/asset.lfld";

    // Names.
    check(platform::is_temp_file_name("a.lfld.tmp-0123456789abcdef"), "is_temp_file_name: ours");
    check(!platform::is_temp_file_name("a.lfld.tmp-0123456789ABCDEF"), "is_temp_file_name: upper case is not ours");
    check(!platform::is_temp_file_name("a.lfld.tmp-123"), "is_temp_file_name: too short");
    check(!platform::is_temp_file_name(".tmp-0123456789abcdef0"), "is_temp_file_name: 17 digits");

    // A write: invisible until committed (O_TMPFILE) or under a temporary name; then the whole file.
    {
        platform::PendingFile file = platform::PendingFile::create_beside(target);
        file.write("hello ", 6);
        check(!fs::exists(target), "before commit: nothing under the name");
        check(temp_files(dir).size() == (unnamed ? 0u : 1u),
              std::string("before commit: ") + (unnamed ? "no name at all" : "one temporary name"));
        check(unnamed == (file.path().rfind("/proc/self/fd/", 0) == 0), "path(): " + file.path());
        int error = 0;
        check(file.seek(0, SEEK_SET, error) == 0 && error == 0, "seek to 0");
        file.write("HELLO", 5);
        check(file.seek(0, SEEK_END, error) == 6, "seek to the end");
        file.write("world", 5);
        file.commit();
    }
    check(read(target) == "HELLO world", "committed: the whole file under the name");
    check(temp_files(dir).empty(), "committed: no temporary file");

    // Discarded: the previous file stays, nothing is left.
    {
        platform::PendingFile file = platform::PendingFile::create_beside(target);
        file.write("partial", 7);
    }
    check(read(target) == "HELLO world", "discarded: the previous file is unchanged");
    check(temp_files(dir).empty(), "discarded: no temporary file");

    // A full disk (a file-size limit, SIGXFSZ ignored): FileError naming the file, saying nothing was written.
    {
        struct rlimit old {};
        getrlimit(RLIMIT_FSIZE, &old);
        signal(SIGXFSZ, SIG_IGN);
        struct rlimit small = old;
        small.rlim_cur = 4096;
        setrlimit(RLIMIT_FSIZE, &small);
        try {
            loopfield::write_file_atomically(target, [](std::ostream& out) {
                const std::string block(1000, 'x');
                for (int i = 0; i < 100; ++i) out << block;
            });
            check(false, "full disk: no error");
        } catch (const FileError& e) {
            check(e.error_number() == EFBIG && contains(e.what(), target + ": cannot write: File too large") &&
                      contains(e.what(), "not written (the file already there is unchanged)"),
                  std::string("full disk: ") + e.what());
        }
        setrlimit(RLIMIT_FSIZE, &old);
        signal(SIGXFSZ, SIG_DFL);
    }
    check(read(target) == "HELLO world", "full disk: the previous file is unchanged");
    check(temp_files(dir).empty(), "full disk: no temporary file");

    // A writer killed while writing: O_TMPFILE leaves nothing; a named file stays until the next
    // process's first write into the folder, which removes it (its lock died with the writer).
    const std::string killed_dir = dir + "/killed";
    fs::create_directories(killed_dir);
    const pid_t child = fork();
    if (child == 0) {
        platform::PendingFile file = platform::PendingFile::create_beside(killed_dir + "/frame.npy");
        file.write("half a frame", 12);
        kill(getpid(), SIGKILL);
        _exit(3);
    }
    int status = 0;
    waitpid(child, &status, 0);
    check(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL, "the writer was killed");
    check(temp_files(killed_dir).size() == (unnamed ? 0u : 1u),
          std::string("after the kill: ") + (unnamed ? "nothing left" : "its temporary file is left"));
    check(!fs::exists(killed_dir + "/frame.npy"), "after the kill: nothing under the name");

    // A live writer's file (locked, in another process) stays; a dead one's is removed.
    write_plain(killed_dir + "/other.npy.tmp-00000000deadbeef", "dead");
    const std::string live = killed_dir + "/live.npy.tmp-00000000000a11fe";
    write_plain(live, "alive");
    int ready[2];
    if (pipe(ready) != 0) throw std::runtime_error("pipe");
    const pid_t holder = fork();
    if (holder == 0) {
        const int fd = open(live.c_str(), O_RDONLY);
        flock(fd, LOCK_EX);
        char c = 'x';
        if (write(ready[1], &c, 1) != 1) _exit(1);
        pause();
        _exit(0);
    }
    char c = 0;
    if (::read(ready[0], &c, 1) != 1) throw std::runtime_error("holder");
    check(platform::remove_stale_temp_files(killed_dir) == (unnamed ? 1 : 2),
          "remove_stale_temp_files: the dead writers' files");
    check(fs::exists(live), "remove_stale_temp_files: a live writer's file stays");
    check(temp_files(killed_dir).size() == 1, "remove_stale_temp_files: only the live one is left");
    kill(holder, SIGKILL);
    waitpid(holder, &status, 0);
    close(ready[0]);
    close(ready[1]);
    // The clean-up at a write: once per directory and process, so a fresh process.
    const pid_t writer = fork();
    if (writer == 0) {
        loopfield::write_file_atomically(killed_dir + "/new.bin", [](std::ostream& out) { out << "new"; });
        _exit(0);
    }
    waitpid(writer, &status, 0);
    check(WIFEXITED(status) && WEXITSTATUS(status) == 0, "a write into the folder");
    check(temp_files(killed_dir).empty(), "the first write into the folder removed the dead writer's file");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::cerr << "usage: pending_file_test WORK_DIR\n";
        return 2;
    }
    const std::string dir = argv[1];
    try {
        fs::remove_all(dir);
        fs::create_directories(dir);
        run(dir);
    } catch (const std::exception& e) {
        check(false, std::string("unexpected exception: ") + e.what());
    }
    std::cout << checks << " checks, " << failures << " failed" << std::endl;
    return failures == 0 ? 0 : 1;
}
