#include "interrupt.hpp"

#include <atomic>
#include <csignal>

namespace pm::cli {

namespace {

CancelToken g_token;
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler may only touch lock-free atomics");

extern "C" void on_signal(int sig) {
    g_signal.store(sig, std::memory_order_relaxed);
    g_token.cancel();
}

void install() {
    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND; // the next Ctrl-C is the default one: ends the process
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

} // namespace

const CancelToken& interrupt_token() {
    static const bool installed = (install(), true);
    (void)installed;
    return g_token;
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }

} // namespace pm::cli
