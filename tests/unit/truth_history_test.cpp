// The plant's truth history for replay (plant/comms/truth_history.hpp): slots per tick and
// vessel, overwritten a history length later, ranges copied in tick order, bounded per call.
#include "plant/comms/truth_history.hpp"

#include <gtest/gtest.h>

namespace flotilla::plant {
namespace {

struct FakeTruth {
  std::int32_t id = 0;
  std::uint64_t tick = 0;
  double value = 0.0;
  std::int32_t vessel_id() const { return id; }
  std::uint64_t seq() const { return tick; }
};

TEST(TruthHistory, CopiesTheTicksAskedInTickAndVesselOrder) {
  TruthHistory<FakeTruth> history({1, 2}, 8);
  for (std::uint64_t k = 0; k < 5; ++k) {
    history.add({2, k, 20.0 + static_cast<double>(k)});
    history.add({1, k, 10.0 + static_cast<double>(k)});
  }
  std::vector<FakeTruth> out;
  EXPECT_EQ(history.copy(1, 3, 100, out), 4u);
  ASSERT_EQ(out.size(), 6u);
  EXPECT_EQ(out[0].id, 1);
  EXPECT_EQ(out[0].tick, 1u);
  EXPECT_EQ(out[1].id, 2);
  EXPECT_EQ(out[5].tick, 3u);
  std::uint64_t oldest = 0, newest = 0;
  ASSERT_TRUE(history.held_range(oldest, newest));
  EXPECT_EQ(oldest, 0u);
  EXPECT_EQ(newest, 4u);
}

TEST(TruthHistory, ForgetsATickOneHistoryLaterAndKeepsTheLastRepeat) {
  TruthHistory<FakeTruth> history({1}, 4);
  history.add({1, 0, 1.0});
  history.add({1, 0, 2.0});  // the waiting repeats of tick 0
  std::vector<FakeTruth> out;
  history.copy(0, 0, 10, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].value, 2.0);
  for (std::uint64_t k = 1; k <= 5; ++k) history.add({1, k, 0.0});
  out.clear();
  EXPECT_EQ(history.copy(0, 5, 10, out), 6u);
  ASSERT_EQ(out.size(), 4u) << "ticks 0 and 1 were overwritten by 4 and 5";
  EXPECT_EQ(out.front().tick, 2u);
  std::uint64_t oldest = 0, newest = 0;
  ASSERT_TRUE(history.held_range(oldest, newest));
  EXPECT_EQ(oldest, 2u);
  EXPECT_EQ(newest, 5u);
}

TEST(TruthHistory, CopiesAtMostTheTicksAskedPerCallAndIgnoresUnknownVessels) {
  TruthHistory<FakeTruth> history({1, 2}, 16);
  for (std::uint64_t k = 0; k < 10; ++k) {
    history.add({1, k, 0.0});
    history.add({2, k, 0.0});
    history.add({7, k, 0.0});
  }
  std::vector<FakeTruth> out;
  EXPECT_EQ(history.copy(0, 9, 3, out), 3u);
  EXPECT_EQ(out.size(), 6u);
  EXPECT_EQ(history.copy(3, 9, 3, out), 6u);
  EXPECT_EQ(out.size(), 12u);
  std::vector<FakeTruth> empty;
  TruthHistory<FakeTruth> none({1}, 4);
  std::uint64_t a = 0, b = 0;
  EXPECT_FALSE(none.held_range(a, b));
  EXPECT_EQ(none.copy(0, 3, 10, empty), 4u);
  EXPECT_TRUE(empty.empty());
}

}  // namespace
}  // namespace flotilla::plant
