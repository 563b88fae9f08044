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
