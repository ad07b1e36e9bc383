// Tests of NetworkFaultSchedule: the network faults of a timeline merged per outgoing link at a
// mission time, and written into a participant's FaultTable only when they change.
#include <gtest/gtest.h>

#include "harness/network_fault_schedule.hpp"

namespace flotilla {
namespace {

constexpr double kDurationS = 100.0;
const std::int32_t kV1 = fault_endpoint_of_vessel(1);
const std::int32_t kV2 = fault_endpoint_of_vessel(2);
const std::int32_t kV3 = fault_endpoint_of_vessel(3);

FaultSpec network(FaultKind kind, double start_s, std::optional<double> end_s) {
  FaultSpec f;
  f.kind = kind;
  f.start_s = start_s;
  f.end_s = end_s;
  return f;
}

// 20% loss 1 -> 2 for the whole run; a 30 ms delay 1 -> 2 and 1 -> 3 on [10, 20); a partition 3 -> 1.
FaultTimeline timeline() {
  FaultTimeline t;
  FaultSpec loss = network(FaultKind::kLoss, 0.0, std::nullopt);
  loss.links.add(kV1, kV2);
  loss.link.loss_probability = 0.2;
  FaultSpec delay = network(FaultKind::kDelay, 10.0, 20.0);
  delay.links.add(kV1, kV2);
  delay.links.add(kV1, kV3);
  delay.link.delay_ms = 30.0;
  delay.link.jitter_ms = 5.0;
  FaultSpec partition = network(FaultKind::kPartition, 0.0, std::nullopt);
  partition.links.add(kV3, kV1);
  FaultSpec kill = network(FaultKind::kKillVessel, 5.0, 6.0);  // not a network fault: ignored
  kill.vessel = 1;
  t.faults[0] = loss;
  t.faults[1] = delay;
  t.faults[2] = partition;
  t.faults[3] = kill;
  t.count = 4;
  return t;
}

TEST(NetworkFaultSchedule, FaultsOfDifferentKindsOnOneLinkMergeWhileBothAreActive) {
  const FaultTimeline t = timeline();
  EXPECT_TRUE(has_network_faults(t));
  const NetworkFaultSchedule s(t, kV1, kDurationS);
  const auto before = s.spec_at(kV2, 5.0);
  EXPECT_DOUBLE_EQ(before.loss_probability, 0.2);
  EXPECT_DOUBLE_EQ(before.delay_ms, 0.0);
  const auto during = s.spec_at(kV2, 10.0);  // start is inclusive
  EXPECT_DOUBLE_EQ(during.loss_probability, 0.2);
  EXPECT_DOUBLE_EQ(during.delay_ms, 30.0);
  EXPECT_DOUBLE_EQ(during.jitter_ms, 5.0);
  EXPECT_DOUBLE_EQ(s.spec_at(kV2, 20.0).delay_ms, 0.0);  // end is exclusive
  EXPECT_FALSE(s.spec_at(kV3, 5.0).active());
  EXPECT_TRUE(s.spec_at(kV3, 15.0).active());
  EXPECT_FALSE(s.spec_at(kV1, 15.0).partition) << "3 -> 1 is not a link of vessel 1";
}

TEST(NetworkFaultSchedule, ApplyWritesOnlyTheOwnLinksAndOnlyWhenTheActiveSetChanges) {
  const FaultTimeline t = timeline();
  dds::faults::FaultTable table(7);
  NetworkFaultSchedule s(t, kV1, kDurationS);
  EXPECT_EQ(s.apply(0.0, table), 1);  // 1 -> 2 loss
  EXPECT_DOUBLE_EQ(table.link(kV1, kV2).loss_probability, 0.2);
  EXPECT_EQ(s.apply(5.5, table), 0);  // the kill is not a network fault: nothing changes
  EXPECT_EQ(s.apply(9.99, table), 0);
  EXPECT_EQ(s.apply(10.0, table), 2);  // the delay starts on 1 -> 2 and 1 -> 3
  EXPECT_DOUBLE_EQ(table.link(kV1, kV3).delay_ms, 30.0);
  EXPECT_EQ(s.apply(20.0, table), 2);  // and ends: 1 -> 3 clear, 1 -> 2 back to loss only
  EXPECT_FALSE(table.link(kV1, kV3).active());
  EXPECT_DOUBLE_EQ(table.link(kV1, kV2).delay_ms, 0.0);
  EXPECT_DOUBLE_EQ(table.link(kV1, kV2).loss_probability, 0.2);
  EXPECT_FALSE(table.link(kV3, kV1).active()) << "another participant's link is left to it";
}

TEST(NetworkFaultSchedule, ATimelineWithoutNetworkFaultsNeedsNoFaultTransport) {
  FaultTimeline t;
  t.faults[0] = network(FaultKind::kFreezePlant, 1.0, 2.0);
  t.count = 1;
  EXPECT_FALSE(has_network_faults(t));
  EXPECT_FALSE(has_network_faults(FaultTimeline{}));
}

}  // namespace
}  // namespace flotilla
