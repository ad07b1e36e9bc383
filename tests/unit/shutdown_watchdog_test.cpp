// Tests of rt::ShutdownWatchdog (common/rt/shutdown_watchdog.hpp): a step that returns in time
// lets the process go on; one that hangs past the bound ends the process with exit 0 (or the
// code it was given: the gateway's verdict) and a line on stderr that names it.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/rt/shutdown_watchdog.hpp"

namespace flotilla::rt {
namespace {

TEST(ShutdownWatchdog, AStepThatReturnsInTimeLetsTheProcessGoOn) {
  const auto start = std::chrono::steady_clock::now();
  { const ShutdownWatchdog bounded(5.0, "a quick step"); }
  // The destructor does not wait out the bound.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
}

TEST(ShutdownWatchdogDeathTest, AStepThatHangsEndsTheProcessWithExitZeroAndSaysSo) {
  EXPECT_EXIT(
      {
        const ShutdownWatchdog bounded(0.2, "the hanging step");
        std::this_thread::sleep_for(std::chrono::seconds(30));
      },
      ::testing::ExitedWithCode(0), "the hanging step did not return within 0.2 s");
}

TEST(ShutdownWatchdogDeathTest, AStepThatHangsEndsTheProcessWithTheExitCodeItWasGiven) {
  EXPECT_EXIT(
      {
        const ShutdownWatchdog bounded(0.2, "the gateway's deletion", 1);
        std::this_thread::sleep_for(std::chrono::seconds(30));
      },
      ::testing::ExitedWithCode(1), "the gateway's deletion did not return within 0.2 s");
}

}  // namespace
}  // namespace flotilla::rt
