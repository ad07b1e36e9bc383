// Tests of LockstepLinkFaults (firmware/comms/lockstep_link_faults.hpp): the network faults of a
// timeline on the links neighbour -> this vessel, at simulated time. Loss at its rate, a
// partition exactly over its window, delay in ticks as its spread says, only the faulted links
// touched, every decision made once, and the same decisions from the same seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "common/config/scenario_loader.hpp"
#include "firmware/comms/lockstep_link_faults.hpp"

namespace flotilla {
namespace {

class LockstepLinkFaultsTest : public ::testing::Test {
 protected:
  // The paper's scenario (4 vessels, 100 Hz, 120 s) with these faults.
  Scenario load(const std::string& faults) {
    std::ifstream paper(std::string(FLOTILLA_SOURCE_DIR) + "/configs/paper.yaml");
    const std::string text((std::istreambuf_iterator<char>(paper)), std::istreambuf_iterator<char>());
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("lockstep_link_faults_test." + std::to_string(++files_) + ".yaml"))
                                 .string();
    std::ofstream(path) << text << "\nfaults:\n" << faults;
    auto loaded = load_scenario(path);
    std::filesystem::remove(path);
    EXPECT_TRUE(std::holds_alternative<Scenario>(loaded))
        << (std::holds_alternative<ConfigError>(loaded) ? std::get<ConfigError>(loaded).message : "");
    return std::holds_alternative<Scenario>(loaded) ? std::get<Scenario>(loaded) : Scenario{};
  }
  // Vessel `me`'s view of `from`'s ticks 0..last.
  static std::vector<std::uint64_t> decisions(LockstepLinkFaults& faults, std::int32_t from, std::uint64_t last) {
    std::vector<std::uint64_t> out;
    for (std::uint64_t seq = 0; seq <= last; ++seq) out.push_back(faults.visible_from_tick(from, seq));
    return out;
  }
  int files_ = 0;
};

TEST_F(LockstepLinkFaultsTest, LossAtItsRateOnlyOnTheFaultedLinksAndRepeatable) {
  const Scenario s = load("  - {kind: loss, start_s: 0, links: [{from: vessel_2, to: vessel_1}], params: {probability: 0.2}}\n");
  LockstepLinkFaults a(s.faults, 1, s.duration_s, 100.0, 7);
  LockstepLinkFaults b(s.faults, 1, s.duration_s, 100.0, 7);
  LockstepLinkFaults other_seed(s.faults, 1, s.duration_s, 100.0, 8);
  const std::vector<std::uint64_t> seen = decisions(a, 2, 11999);
  int lost = 0;
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    if (seen[seq] == LockstepLinkFaults::kLost) ++lost;
    else EXPECT_EQ(seen[seq], seq + 1) << "a survivor of a loss-only link is seen at the next tick";
  }
  // 12000 ticks at p = 0.2: sd 0.37 %; within 1.5 % of the rate
  EXPECT_NEAR(lost / 12000.0, 0.2, 0.015);
  EXPECT_EQ(a.lost(), static_cast<std::uint64_t>(lost));
  EXPECT_EQ(decisions(b, 2, 11999), seen) << "same seed, same decisions";
  EXPECT_NE(decisions(other_seed, 2, 11999), seen);
  // Links without a fault: vessel 3 -> 1, and vessel 1 -> 2 seen from vessel 2
  for (std::uint64_t seq = 0; seq < 1000; ++seq) EXPECT_EQ(a.visible_from_tick(3, seq), seq + 1);
  LockstepLinkFaults at_two(s.faults, 2, s.duration_s, 100.0, 7);
  for (std::uint64_t seq = 0; seq < 1000; ++seq) EXPECT_EQ(at_two.visible_from_tick(1, seq), seq + 1);
}

TEST_F(LockstepLinkFaultsTest, APartitionLosesExactlyTheTicksOfItsWindow) {
  const Scenario s = load("  - {kind: partition, start_s: 8, end_s: 11, isolate: vessel_2}\n");
  LockstepLinkFaults at_one(s.faults, 1, s.duration_s, 100.0, 1);
  const std::vector<std::uint64_t> seen = decisions(at_one, 2, 2000);
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    const bool in_window = seq >= 800 && seq < 1100;
    EXPECT_EQ(seen[seq], in_window ? LockstepLinkFaults::kLost : seq + 1) << "tick " << seq;
  }
  // both ways: vessel 2 does not hear vessel 1 either
  LockstepLinkFaults at_two(s.faults, 2, s.duration_s, 100.0, 1);
  EXPECT_EQ(at_two.visible_from_tick(1, 900), LockstepLinkFaults::kLost);
}

TEST_F(LockstepLinkFaultsTest, DelayInTicksFollowsItsSpread) {
  // 50 +- 20 ms at a 10 ms period: arrival 30..70 ms after the send, so seen 3..7 ticks later than
  // without delay (floor), 4.5 on average
  const Scenario s = load(
      "  - {kind: delay, start_s: 0, links: [{from: vessels, to: vessels}], params: {delay_ms: 50, jitter_ms: 20}}\n");
  LockstepLinkFaults faults(s.faults, 4, s.duration_s, 100.0, 3);
  double sum = 0.0;
  const std::vector<std::uint64_t> seen = decisions(faults, 1, 9999);
  for (std::uint64_t seq = 0; seq < seen.size(); ++seq) {
    ASSERT_NE(seen[seq], LockstepLinkFaults::kLost);
    const std::uint64_t late = seen[seq] - seq - 1;
    EXPECT_GE(late, 3u);
    EXPECT_LE(late, 7u);
    sum += static_cast<double>(late);
  }
  EXPECT_NEAR(sum / 10000.0, 4.5, 0.1);
  EXPECT_EQ(faults.delayed(), 10000u);
}

TEST_F(LockstepLinkFaultsTest, EachTickIsDecidedOnce) {
  const Scenario s = load("  - {kind: loss, start_s: 0, links: [{from: vessels, to: vessels}], params: {probability: 1.0}}\n");
  LockstepLinkFaults faults(s.faults, 1, s.duration_s, 100.0, 1);
  EXPECT_EQ(faults.visible_from_tick(2, 5), LockstepLinkFaults::kLost);
  // a repeat (or an older tick) is not drawn again
  EXPECT_EQ(faults.visible_from_tick(2, 5), 6u);
  EXPECT_EQ(faults.visible_from_tick(2, 4), 5u);
  EXPECT_EQ(faults.lost(), 1u);
  EXPECT_EQ(faults.visible_from_tick(2, 6), LockstepLinkFaults::kLost);
}

}  // namespace
}  // namespace flotilla
