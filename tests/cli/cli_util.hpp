// Running the built `loopfield` tool from a test.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>

inline std::string test_tmp(const std::string& name) { return std::string(LOOPFIELD_TEST_TMP) + "/" + name; }

// Runs `loopfield ARGS`, returns its exit code; its stdout and stderr go to *log.
inline int run_cli(const std::string& args, std::string* log = nullptr) {
    const std::string out = test_tmp("cli-" + std::to_string(std::hash<std::string>{}(args)) + ".log");
    const int rc = std::system((std::string(LOOPFIELD_CLI) + " " + args + " > " + out + " 2>&1").c_str());
    if (log) {
        std::ifstream in(out);
        std::stringstream s;
        s << in.rdbuf();
        *log = s.str();
    }
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

inline std::string read_text(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Runs `loopfield ARGS` with stdout and stderr apart (for --json output), returns its exit code.
inline int run_cli_split(const std::string& args, std::string* out, std::string* err) {
    const std::string base = test_tmp("cli-" + std::to_string(std::hash<std::string>{}(args)));
    const int rc = std::system(
        (std::string(LOOPFIELD_CLI) + " " + args + " > " + base + ".out 2> " + base + ".err").c_str());
    if (out) *out = read_text(base + ".out");
    if (err) *err = read_text(base + ".err");
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
