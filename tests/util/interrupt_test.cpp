// util::InterruptScope: inside it SIGINT and SIGTERM are noted for the job to poll instead of
// ending the process; outside it the previous handlers are back.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <thread>

#include "core/util/interrupt.h"

using namespace vklabel;

namespace {

int seen_outside = 0;
void outside(int signal) { seen_outside = signal; }

}  // namespace

TEST(InterruptScope, NotesTheSignalForTheJobAndRestoresTheHandlerAfter) {
  std::signal(SIGTERM, outside);
  {
    const util::InterruptScope scope;
    EXPECT_EQ(util::interruptSignal(), 0);
    std::raise(SIGTERM);
    EXPECT_EQ(util::interruptSignal(), SIGTERM);
    EXPECT_STREQ(util::signalName(util::interruptSignal()), "SIGTERM");
    EXPECT_EQ(seen_outside, 0);
  }
  std::raise(SIGTERM);
  EXPECT_EQ(seen_outside, SIGTERM);
  std::signal(SIGTERM, SIG_DFL);
  {
    const util::InterruptScope scope;  // a new scope starts with no signal noted
    EXPECT_EQ(util::interruptSignal(), 0);
    std::raise(SIGINT);
    EXPECT_EQ(util::interruptSignal(), SIGINT);
  }
}

TEST(InterruptScope, ASecondSignalEndsTheProcessAtOnce) {
  EXPECT_EXIT(
      {
        const util::InterruptScope scope;
        std::raise(SIGINT);
        std::this_thread::sleep_for(std::chrono::milliseconds(600));
        std::raise(SIGINT);
        std::_Exit(0);  // not reached
      },
      testing::KilledBySignal(SIGINT), "");
}

// `timeout` and schedulers send a signal to the process and then to its group: the echo that comes
// at once is the same request, and the job still stops on its own.
TEST(InterruptScope, TheSameSignalEchoedAtOnceIsOneRequest) {
  EXPECT_EXIT(
      {
        const util::InterruptScope scope;
        std::raise(SIGINT);
        std::raise(SIGINT);
        std::_Exit(util::interruptSignal() == SIGINT ? 3 : 4);
      },
      testing::ExitedWithCode(3), "");
}
