// The hand-off of each control step's report to the comms' transmit thread (take_step_report in
// firmware/executive/control_loop.hpp): every step is taken exactly once, also when the
// transmit thread's wait times out between the control thread's write and its post.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

#include "common/rt/mono_clock.hpp"
#include "firmware/executive/control_loop.hpp"

namespace flotilla {
namespace {

constexpr std::int64_t kNoWaitNs = 0;
constexpr std::int64_t kShortWaitNs = 1'000'000;  // 1 ms

StepReport step_report(std::uint64_t step) {
  StepReport report;
  report.step = step;
  report.sensor_seq = step;
  report.publish_command = true;
  return report;
}

TEST(StepReportHandoff, AReportWrittenButNotYetPostedIsTakenByAWaitThatTimesOut) {
  // GIVEN the control thread has written step 50's report and not yet posted it
  VesselMailboxes mailboxes;
  mailboxes.report.write(step_report(50));
  // WHEN the transmit thread's wait times out now
  StepReport taken;
  const bool fresh = take_step_report(mailboxes, taken, kNoWaitNs);
  // THEN it takes step 50 (its command goes out), and the post that follows gives nothing twice
  EXPECT_TRUE(fresh);
  EXPECT_EQ(taken.step, 50U);
  mailboxes.report_ready.post();
  EXPECT_FALSE(take_step_report(mailboxes, taken, kShortWaitNs));
}

TEST(StepReportHandoff, APostedReportIsTakenOnceAndAWaitWithoutOneTakesNothing) {
  // GIVEN step 7's report written and posted
  VesselMailboxes mailboxes;
  mailboxes.report.write(step_report(7));
  mailboxes.report_ready.post();
  // WHEN taken twice THEN the first gives step 7, the second (no new step) nothing
  StepReport taken;
  EXPECT_TRUE(take_step_report(mailboxes, taken, kShortWaitNs));
  EXPECT_EQ(taken.step, 7U);
  EXPECT_FALSE(take_step_report(mailboxes, taken, kShortWaitNs));
}

TEST(StepReportHandoffStress, EveryLockstepStepIsTakenWhenTheControlThreadIsPreemptedBeforeItsPost) {
  // GIVEN a control thread that, like lockstep, writes step k only once step k-1 was taken, and
  // is held up between its write and its post (preempted, as on a loaded machine) while the
  // transmit thread waits with a timeout about as long
  constexpr std::uint64_t kSteps = 2'000;
  constexpr std::int64_t kHeldNs = 200'000;      // 0.2 ms between write and post
  constexpr std::int64_t kGiveUpNs = 2'000'000'000;  // a step not taken within 2 s is lost
  VesselMailboxes mailboxes;
  std::atomic<std::uint64_t> taken_up_to{0};
  std::atomic<bool> lost{false};
  std::thread control([&] {
    for (std::uint64_t k = 1; k <= kSteps && !lost; ++k) {
      mailboxes.report.write(step_report(k));
      const std::int64_t held_until_ns = rt::monotonic_now_ns() + (k % 2 == 0 ? kHeldNs : 0);
      while (rt::monotonic_now_ns() < held_until_ns) {
      }
      mailboxes.report_ready.post();
      const std::int64_t give_up_ns = rt::monotonic_now_ns() + kGiveUpNs;
      while (taken_up_to.load() < k) {
        if (rt::monotonic_now_ns() > give_up_ns) lost = true;
        if (lost) break;
        std::this_thread::yield();
      }
    }
  });
  // WHEN the transmit thread takes reports with 0.1 ms waits until every step is in or one is lost
  std::uint64_t taken_count = 0;
  std::uint64_t out_of_order = 0;
  while (taken_up_to.load() < kSteps && !lost) {
    StepReport report;
    if (!take_step_report(mailboxes, report, 100'000)) continue;
    ++taken_count;
    if (report.step != taken_up_to.load() + 1) ++out_of_order;
    taken_up_to.store(report.step);
  }
  control.join();
  // THEN no step was lost, each was taken once, in order
  EXPECT_FALSE(lost.load()) << "a step was never taken after " << taken_up_to.load();
  EXPECT_EQ(taken_count, kSteps);
  EXPECT_EQ(out_of_order, 0U);
}

}  // namespace
}  // namespace flotilla
