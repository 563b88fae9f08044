// loopfield CLI — Ctrl-C during a long command: stop at the next frame, write nothing, say so.
#pragma once

#include <atomic>

namespace loopfield::cli {

/// The exit code of a command stopped by Ctrl-C (SIGINT) or SIGTERM: 128 + SIGINT, as shells
/// report a process ended by Ctrl-C.
constexpr int exit_interrupted = 130;

/// While one lives, Ctrl-C (SIGINT) and SIGTERM set flag() instead of ending the process, so a
/// bake given it as BakeControl::cancel throws Cancelled before its next frame and its output is
/// discarded (atomic_file.hpp: the previous file stays as it was). A second Ctrl-C ends the
/// process at once, as usual. The handlers before it are restored when it is destroyed; one at a
/// time (it is the process's, not a thread's).
class InterruptScope {
public:
    InterruptScope();
    ~InterruptScope();
    InterruptScope(const InterruptScope&) = delete;
    InterruptScope& operator=(const InterruptScope&) = delete;

    /// For BakeControl::cancel. Lock-free, set from the signal handler.
    static const std::atomic<bool>* flag();
    /// Whether Ctrl-C or SIGTERM arrived since the scope began.
    static bool interrupted();
};

/// What main() prints (stderr) for an interrupted command and the code it returns: "loopfield:
/// interrupted (Ctrl-C): <what>; nothing was written (a file already there is unchanged)".
int report_interrupted(const char* what);

}  // namespace loopfield::cli
