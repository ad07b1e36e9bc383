// Tests of LockstepLinkFaults (harness/lockstep_link_faults.hpp): the network faults of a
// timeline on the links into one process, at simulated time. Loss at its rate, a partition exactly
// over its window, delay in ticks as its spread says, a vessel's sensor dropout as a loss of the
// plant's samples, only the faulted links touched, every decision made once, and the same
// decisions from the same seed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "harness/lockstep_link_faults.hpp"

namespace flotilla {
namespace {

class LockstepLinkFaultsTest : public ::testing::Test {
 protected:
  // The paper's scenario (4 vessels, 100 Hz, 120 s) with these faults.
  Scenario load(const std::string& faults) {
    std::ifstream paper(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml");
    const std::string text((std::istreambuf_iterator<char>(paper)), std::istreambuf_iterator<char>());
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("lockstep_link_faults_test." + std::to_string(::getpid()) + "." + std::to_string(++files_) + ".yaml"))
                                 .string();
    std::ofstream(path) << text << "\nfaults:\n" << faults;
    auto loaded = load_scenario(path);
    std::filesystem::remove(path);
    EXPECT_TRUE(std::holds_alternative<Scenario>(loaded))
        << (std::holds_alternative<ConfigError>(loaded) ? std::get<ConfigError>(loaded).message : "");
    return std::holds_alternative<Scenario>(loaded) ? std::get<Scenario>(loaded) : Scenario{};
  }
  // The receiver's view of vessel `from`'s ticks 0..last: how late each arrives, or kLost.
  static std::vector<std::uint64_t> decisions(LockstepLinkFaults& faults, std::int32_t from, std::uint64_t last) {
    std::vector<std::uint64_t> out;
    for (std::uint64_t seq = 0; seq <= last; ++seq) out.push_back(faults.late_ticks(fault_endpoint_of_vessel(from), seq));
    return out;
  }
  static constexpr std::int32_t v(std::int32_t id) { return fault_endpoint_of_vessel(id); }
  int files_ = 0;
};

TEST_F(LockstepLinkFaultsTest, LossAtItsRateOnlyOnTheFaultedLinksAndRepeatable) {
  const Scenario s = load("  - {kind: loss, start_s: 0, links: [{from: vessel_2, to: vessel_1}], params: {probability: 0.2}}\n");
  LockstepLinkFaults a(s.faults, v(1), s.duration_s, 100.0, 7);
  LockstepLinkFaults b(s.faults, v(1), s.duration_s, 100.0, 7);
  LockstepLinkFaults other_seed(s.faults, v(1), s.duration_s, 100.0, 8);
  const std::vector<std::uint64_t> seen = decisions(a, 2, 11999);
  int lost = 0;
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    if (seen[seq] == LockstepLinkFaults::kLost) ++lost;
    else EXPECT_EQ(seen[seq], 0u) << "a survivor of a loss-only link arrives on time";
  }
  // 12000 ticks at p = 0.2: sd 0.37 %; within 1.5 % of the rate
  EXPECT_NEAR(lost / 12000.0, 0.2, 0.015);
  EXPECT_EQ(a.lost(), static_cast<std::uint64_t>(lost));
  EXPECT_EQ(decisions(b, 2, 11999), seen) << "same seed, same decisions";
  EXPECT_NE(decisions(other_seed, 2, 11999), seen);
  // Links without a fault: vessel 3 -> 1, and vessel 1 -> 2 seen from vessel 2
  for (std::uint64_t seq = 0; seq < 1000; ++seq) EXPECT_EQ(a.late_ticks(v(3), seq), 0u);
  LockstepLinkFaults at_two(s.faults, v(2), s.duration_s, 100.0, 7);
  for (std::uint64_t seq = 0; seq < 1000; ++seq) EXPECT_EQ(at_two.late_ticks(v(1), seq), 0u);
  for (std::uint64_t seq = 0; seq < 1000; ++seq) EXPECT_EQ(a.late_ticks(kFaultEndpointPlant, seq), 0u);
}

TEST_F(LockstepLinkFaultsTest, APartitionLosesExactlyTheTicksOfItsWindow) {
  const Scenario s = load("  - {kind: partition, start_s: 8, end_s: 11, isolate: vessel_2}\n");
  LockstepLinkFaults at_one(s.faults, v(1), s.duration_s, 100.0, 1);
  const std::vector<std::uint64_t> seen = decisions(at_one, 2, 2000);
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    const bool in_window = seq >= 800 && seq < 1100;
    EXPECT_EQ(seen[seq], in_window ? LockstepLinkFaults::kLost : 0u) << "tick " << seq;
  }
  // both ways: vessel 2 does not hear vessel 1 either
  LockstepLinkFaults at_two(s.faults, v(2), s.duration_s, 100.0, 1);
  EXPECT_EQ(at_two.late_ticks(v(1), 900), LockstepLinkFaults::kLost);
}

TEST_F(LockstepLinkFaultsTest, DelayInTicksFollowsItsSpread) {
  // 50 +- 20 ms at a 10 ms period: arrival 30..70 ms after the send, so seen 3..7 ticks later than
  // without delay (floor), 4.5 on average
  const Scenario s = load(
      "  - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 50, jitter_ms: 20}}\n");
  LockstepLinkFaults faults(s.faults, v(4), s.duration_s, 100.0, 3);
  double sum = 0.0;
  const std::vector<std::uint64_t> seen = decisions(faults, 1, 9999);
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    ASSERT_NE(seen[seq], LockstepLinkFaults::kLost);
    const std::uint64_t late = seen[seq];
    EXPECT_GE(late, 3u);
    EXPECT_LE(late, 7u);
    sum += static_cast<double>(late);
  }
  EXPECT_NEAR(sum / 10000.0, 4.5, 0.1);
  EXPECT_EQ(faults.delayed(), 10000u);
}

TEST_F(LockstepLinkFaultsTest, EachTickIsDecidedOnce) {
  const Scenario s = load("  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 1.0}}\n");
  LockstepLinkFaults faults(s.faults, v(1), s.duration_s, 100.0, 1);
  EXPECT_EQ(faults.late_ticks(v(2), 5), LockstepLinkFaults::kLost);
  // a repeat (or an older tick) is not drawn again
  EXPECT_EQ(faults.late_ticks(v(2), 5), 0u);
  EXPECT_EQ(faults.late_ticks(v(2), 4), 0u);
  EXPECT_EQ(faults.lost(), 1u);
  EXPECT_EQ(faults.late_ticks(v(2), 6), LockstepLinkFaults::kLost);
}

TEST_F(LockstepLinkFaultsTest, ASensorDropoutLosesThePlantsSamplesOfThatVesselOnly) {
  const Scenario s = load("  - {kind: sensor_dropout, vessel: 1, start_s: 20, end_s: 21}\n"
                          "  - {kind: loss, start_s: 0, links: [{from: vessel_2, to: plant}], params: {probability: 1.0}}\n");
  LockstepLinkFaults at_one(s.faults, v(1), s.duration_s, 100.0, 1);
  LockstepLinkFaults at_three(s.faults, v(3), s.duration_s, 100.0, 1);
  for (std::uint64_t seq = 1900; seq < 2200; ++seq) {
    const bool dropped = seq >= 2000 && seq < 2100;
    EXPECT_EQ(at_one.late_ticks(kFaultEndpointPlant, seq), dropped ? LockstepLinkFaults::kLost : 0u) << seq;
    EXPECT_EQ(at_three.late_ticks(kFaultEndpointPlant, seq), 0u) << seq;
  }
  EXPECT_EQ(at_one.lost(), 100u);
  // the plant's view of vessel 2's commands: every one lost; of vessel 1's: none
  LockstepLinkFaults at_plant(s.faults, kFaultEndpointPlant, s.duration_s, 100.0, 1);
  EXPECT_EQ(at_plant.late_ticks(v(2), 10), LockstepLinkFaults::kLost);
  EXPECT_EQ(at_plant.late_ticks(v(1), 10), 0u);
}

}  // namespace
}  // namespace flotilla
