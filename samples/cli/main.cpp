// loopfield — the command-line bake tool.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "commands.hpp"
#include "interrupt.hpp"
#include "loopfield/error.hpp"
#include "loopfield/version.hpp"

namespace loopfield::cli {

std::vector<RegisteredCommand>& registered_commands() {
    static std::vector<RegisteredCommand> commands;
    return commands;
}

CommandRegistrar::CommandRegistrar(const char* name, CommandFactory add) {
    registered_commands().push_back({name, add});
}

namespace {
bool quiet_flag = false;

double now_seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// "12 s", "3 min 5 s".
std::string duration_text(double seconds) {
    char buf[48];
    if (seconds < 60) std::snprintf(buf, sizeof buf, "%.0f s", std::max(0.0, seconds));
    else std::snprintf(buf, sizeof buf, "%d min %d s", int(seconds / 60), int(std::fmod(seconds, 60.0)));
    return buf;
}
}  // namespace

void add_quiet_flag(CLI::App& command) {
    command.add_flag("--quiet,-q", quiet_flag, "Print no progress lines (results, warnings and errors still)");
}

bool quiet() { return quiet_flag; }

Progress::Progress(std::string label)
    : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0), quiet_(quiet_flag), start_(now_seconds()),
      last_line_(start_) {}

Progress::~Progress() {
    if (shown_ && tty_) std::fputc('\n', stderr);
}

void Progress::update(int done, int total, const std::string& detail) {
    if (quiet_) return;
    const double now = now_seconds(), elapsed = now - start_;
    const double rate = elapsed > 0 ? done / elapsed : 0.0;
    const bool last = done >= total;
    std::string timing;
    char buf[96];
    if (last) {
        std::snprintf(buf, sizeof buf, "in %.1f s", elapsed);
        timing = buf;
    } else if (rate > 0) {
        std::snprintf(buf, sizeof buf, "%.3g/s, %s left", rate, duration_text((total - done) / rate).c_str());
        timing = buf;
    }
    if (tty_) {
        const int width = 30;
        const int filled = total > 0 ? std::clamp(done * width / total, 0, width) : 0;
        std::fprintf(stderr, "\r%-10s [%.*s%*s] %d/%d %s %s\x1b[K", label_.c_str(), filled,
                     "==============================", width - filled, "", done, total, timing.c_str(), detail.c_str());
        std::fflush(stderr);
        shown_ = true;
    } else if ((last && !finished_) || (!last && now - last_line_ >= 5.0)) {
        std::fprintf(stderr, "%-10s %d/%d, %s%s%s\n", label_.c_str(), done, total, timing.c_str(),
                     detail.empty() ? "" : ", ", detail.c_str());
        last_line_ = now;
        shown_ = true;
    }
    finished_ = last;
}

}  // namespace loopfield::cli

int main(int argc, char** argv) {
    using namespace loopfield::cli;
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // log lines appear as they happen, also in a pipe
    CLI::App app{"loopfield — bake seamlessly looping 3D velocity fields (staggered flow-line loops)"};
    app.require_subcommand(1);
    auto& commands = registered_commands();
    std::sort(commands.begin(), commands.end(),
              [](const RegisteredCommand& a, const RegisteredCommand& b) { return std::string(a.name) < b.name; });
    for (const RegisteredCommand& c : commands) c.add(app);
    app.set_version_flag("--version", std::string("loopfield ") + loopfield::version_string());
    app.footer("Exit codes: 0 success, 1 the data or a file was refused, 2 the command line was.");
    // CLI11 would say "A subcommand is required" for a misspelt one: name it and the commands.
    if (argc > 1 && argv[1][0] != '-' &&
        std::none_of(commands.begin(), commands.end(), [&](const RegisteredCommand& c) { return c.name == std::string(argv[1]); })) {
        std::string names;
        for (const RegisteredCommand& c : commands) names += (names.empty() ? "" : ", ") + std::string(c.name);
        std::cerr << "loopfield: usage error: unknown command '" << argv[1] << "' (commands: " << names
                  << "; loopfield --help)\n";
        return exit_usage_error;
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help, --version
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return exit_usage_error;
    } catch (const loopfield::Cancelled& e) {  // Ctrl-C in a command that polls InterruptScope::flag()
        return report_interrupted(e.what());
    } catch (const UsageError& e) {
        std::cerr << "loopfield: usage error: " << e.what() << "\n";
        return exit_usage_error;
    } catch (const loopfield::Error& e) {
        std::cerr << "loopfield: error: " << e.what() << "\n";
        return exit_data_error;
    } catch (const std::exception& e) {
        std::cerr << "loopfield: unexpected error: " << e.what() << "\n";
        return exit_data_error;
    }
    return exit_ok;
}
