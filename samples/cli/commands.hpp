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

/// Progress on stderr when it is a terminal ("bake  37/60 ..."), silent otherwise.
class Progress {
public:
    explicit Progress(std::string label);
    ~Progress();
    void update(int done, int total, const std::string& detail = {});

private:
    std::string label_;
    bool tty_;
    bool shown_ = false;
};

}  // namespace loopfield::cli
