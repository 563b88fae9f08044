#include "interrupt.hpp"

#include <csignal>
#include <cstdio>

namespace loopfield::cli {
namespace {

static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set from a signal handler");
std::atomic<bool> interrupt_flag{false};

using Handler = void (*)(int);
Handler previous_int = SIG_DFL;
Handler previous_term = SIG_DFL;

extern "C" void on_interrupt(int signal_number) {
    if (interrupt_flag.exchange(true)) {
        // The second time: the user means it. End the process as the signal would have.
        std::signal(signal_number, SIG_DFL);
        std::raise(signal_number);
        return;
    }
#if !defined(_WIN32)
    std::signal(signal_number, on_interrupt);  // where signal() resets the handler (System V)
#endif
}

}  // namespace

InterruptScope::InterruptScope() {
    interrupt_flag.store(false);
    previous_int = std::signal(SIGINT, on_interrupt);
    previous_term = std::signal(SIGTERM, on_interrupt);
    if (previous_int == SIG_ERR) previous_int = SIG_DFL;
    if (previous_term == SIG_ERR) previous_term = SIG_DFL;
    // A signal the parent had us ignore (nohup, a background job of a script) stays ignored.
    if (previous_int == SIG_IGN) std::signal(SIGINT, SIG_IGN);
    if (previous_term == SIG_IGN) std::signal(SIGTERM, SIG_IGN);
}

InterruptScope::~InterruptScope() {
    std::signal(SIGINT, previous_int);
    std::signal(SIGTERM, previous_term);
}

const std::atomic<bool>* InterruptScope::flag() { return &interrupt_flag; }

bool InterruptScope::interrupted() { return interrupt_flag.load(); }

int report_interrupted(const char* what) {
    std::fprintf(stderr, "loopfield: interrupted (Ctrl-C): %s; nothing was written (a file already there is unchanged)\n",
                 what);
    return exit_interrupted;
}

}  // namespace loopfield::cli
