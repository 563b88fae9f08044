// loopfield CLI — each subcommand lives in its own cmd_*.cpp and registers itself here.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace loopfield::cli {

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
