// loopfield — the command-line bake tool.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "commands.hpp"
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

Progress::Progress(std::string label) : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() {
    if (shown_) std::fputc('\n', stderr);
}

void Progress::update(int done, int total, const std::string& detail) {
    if (!tty_) return;
    const int width = 30;
    const int filled = total > 0 ? std::clamp(done * width / total, 0, width) : 0;
    std::fprintf(stderr, "\r%-10s [%.*s%*s] %d/%d %s\x1b[K", label_.c_str(), filled, "==============================",
                 width - filled, "", done, total, detail.c_str());
    std::fflush(stderr);
    shown_ = true;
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
    try {
        app.parse(argc, argv);
    } catch (const CLI::Success& e) {  // --help, --version
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return exit_usage_error;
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
