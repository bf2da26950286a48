#include "core/util/interrupt.h"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>

namespace vklabel::util {

namespace {

std::atomic<int> received{0};
std::atomic<long long> received_at_ns{0};
static_assert(std::atomic<int>::is_always_lock_free, "read and written from a signal handler");
static_assert(std::atomic<long long>::is_always_lock_free, "read and written from a signal handler");

// One signal can arrive twice: `timeout` and job schedulers send it to the process and then to its
// process group. A second one within this time is that echo, not a user asking again.
constexpr long long kEchoNs = 500'000'000;

long long monotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  return (long long)now.tv_sec * 1'000'000'000 + now.tv_nsec;
}

void onSignal(int signal) {
  const long long now = monotonicNs();
  int expected = 0;
  if (received.compare_exchange_strong(expected, signal)) {
    received_at_ns = now;
    return;
  }
  if (now - received_at_ns.load() < kEchoNs) return;
  std::signal(signal, SIG_DFL);  // the second one: what the user gets without a scope
  std::raise(signal);
}

struct sigaction previous_int, previous_term;

}  // namespace

InterruptScope::InterruptScope() {
  received = 0;
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptScope::~InterruptScope() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int interruptSignal() { return received.load(); }

const char* signalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  static thread_local char name[24];
  std::snprintf(name, sizeof name, "signal %d", signal);
  return name;
}

}  // namespace vklabel::util
