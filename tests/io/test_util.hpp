// Shared helpers for the io tests.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "loopfield/error.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::test {

/// A fresh, empty scratch directory for one test.
inline std::string scratch_dir(const std::string& name) {
    const std::filesystem::path dir = std::filesystem::path(LOOPFIELD_TEST_TMP) / ("io_" + name);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir.string();
}

/// A frame with a distinct, smooth value per voxel and component.
inline Frame pattern_frame(const Grid& g, float phase = 0.0f) {
    Frame f(g.voxel_count());
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x)
                f[g.index(x, y, z)] = {std::sin(0.3f * x + phase) + 0.01f * z, std::cos(0.2f * y - phase) - 0.5f,
                                       0.001f * float(g.index(x, y, z)) + phase};
    return f;
}

/// Runs f, expects loopfield::Error whose message contains every given piece.
template <class F>
void expect_error(F&& f, std::initializer_list<std::string> pieces) {
    try {
        f();
        ADD_FAILURE() << "no Error thrown";
    } catch (const Error& e) {
        const std::string msg = e.what();
        for (const std::string& p : pieces) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    }
}

/// No leftover temporary files (".tmp-") in a directory.
inline int temp_files_in(const std::string& dir) {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    return n;
}

}  // namespace loopfield::test

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <sys/wait.h>

namespace loopfield::test {

#ifdef LOOPFIELD_CLI
/// Runs `loopfield ARGS`; returns the exit code, with stdout and stderr in *log.
inline int run_cli(const std::string& args, std::string* log) {
    const std::string out = std::string(LOOPFIELD_TEST_TMP) + "/io-cli-" + std::to_string(std::hash<std::string>{}(args)) + ".log";
    const int rc = std::system((std::string(LOOPFIELD_CLI) + " " + args + " > " + out + " 2>&1").c_str());
    std::ifstream in(out);
    std::stringstream s;
    s << in.rdbuf();
    *log = s.str();
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
#endif

}  // namespace loopfield::test
