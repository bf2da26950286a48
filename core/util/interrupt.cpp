#include "core/util/interrupt.h"

#include <atomic>
#include <csignal>
#include <cstdio>

namespace vklabel::util {

namespace {

std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free, "read and written from a signal handler");

void onSignal(int signal) {
  if (received.exchange(signal) != 0) {  // the second one: what the user gets without a scope
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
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
