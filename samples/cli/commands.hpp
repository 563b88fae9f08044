// loopfield CLI — each subcommand lives in its own cmd_*.cpp and registers itself here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "loopfield/error.hpp"

namespace loopfield::cli {

/// Exit codes: 0 success, 1 the data or a file was refused, 2 the command line was.
enum ExitCode { exit_ok = 0, exit_data_error = 1, exit_usage_error = 2 };

/// A command line that cannot be right whatever the data: an option that does not apply, two
/// options that exclude each other. Exits with exit_usage_error.
class UsageError : public Error {
public:
    using Error::Error;
};

/// Adds one subcommand to the app (options and callback).
using CommandFactory = void (*)(CLI::App& app);

/// A file registers its subcommands with a static instance:
///   static const CommandRegistrar registrar{"bake", add_bake_command};
struct CommandRegistrar {
    CommandRegistrar(const char* name, CommandFactory add);
};

struct RegisteredCommand {
    const char* name;
    CommandFactory add;
};
std::vector<RegisteredCommand>& registered_commands();

/// Progress on stderr: on a terminal a bar redrawn in place ("bake  [====  ] 37/60 4.1/s 6 s left"),
/// otherwise plain lines, one every 5 seconds and one when done. Silent with --quiet.
class Progress {
public:
    explicit Progress(std::string label);
    ~Progress();
    void update(int done, int total, const std::string& detail = {});

private:
    std::string label_;
    bool tty_;
    bool quiet_;
    bool shown_ = false;
    bool finished_ = false;
    double start_ = 0.0;       // seconds, steady clock
    double last_line_ = 0.0;   // when the last plain line was printed
};

/// Adds --quiet (no progress lines) to a long-running command.
void add_quiet_flag(CLI::App& command);
/// Whether --quiet was given.
bool quiet();

}  // namespace loopfield::cli
