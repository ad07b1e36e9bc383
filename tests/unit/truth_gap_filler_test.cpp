// The rejoining gateway's gap filler (gateway/recording/truth_gap_filler.hpp): what it holds back,
// what it asks the plant for and when, when it closes, and what it hands back.
#include "gateway/recording/truth_gap_filler.hpp"

#include <gtest/gtest.h>

namespace flotilla::gateway {
namespace {

VesselTruth sample(std::int32_t vessel, std::uint64_t seq) {
  VesselTruth t;
  t.vessel_id = vessel;
  t.seq = seq;
  t.stamp_s = static_cast<double>(seq) / 100.0;
  return t;
}

using Live = TruthGapFiller::Live;

TEST(TruthGapFiller, AsksForNothingBeforeTheFirstLiveSample) {
  TruthGapFiller gap(2, 100);
  EXPECT_FALSE(gap.request_due(0.0, true).has_value());
  EXPECT_TRUE(gap.open());
  EXPECT_FALSE(gap.last_seq().has_value());
}

TEST(TruthGapFiller, ClosesAtOnceWhenTheFirstLiveTickIsTheFirstMissing) {
  TruthGapFiller gap(2, 100);
  EXPECT_EQ(gap.on_live(sample(1, 100), 0.0), Live::kRecord);
  EXPECT_FALSE(gap.open());
  EXPECT_FALSE(gap.gave_up());
  EXPECT_FALSE(gap.request_due(0.0, true).has_value());
}

TEST(TruthGapFiller, HoldsLiveTicksAsksForTheGapAndReleasesThemInOrderOnceFilled) {
  TruthGapFiller gap(2, 100);
  EXPECT_EQ(gap.on_live(sample(1, 105), 0.0), Live::kHeld);
  EXPECT_EQ(gap.on_live(sample(2, 105), 0.0), Live::kHeld);
  EXPECT_EQ(gap.on_live(sample(1, 106), 0.0), Live::kHeld);
  ASSERT_TRUE(gap.last_seq().has_value());
  EXPECT_EQ(*gap.last_seq(), 104u);
  EXPECT_EQ(gap.samples_missing(), 10u);  // ticks 100..104 of 2 vessels

  EXPECT_FALSE(gap.request_due(0.0, false).has_value()) << "no request before the plant's reader is matched";
  const auto request = gap.request_due(0.0, true);
  ASSERT_TRUE(request.has_value());
  EXPECT_EQ(request->id, 1u);
  EXPECT_EQ(request->first_seq, 100u);
  EXPECT_EQ(request->last_seq, 104u);
  EXPECT_FALSE(gap.request_due(0.5, true).has_value()) << "not again within the retry period";

  for (std::uint64_t seq = 100; seq <= 104; ++seq) {
    EXPECT_TRUE(gap.on_replayed(sample(1, seq), 0.1));
    EXPECT_FALSE(gap.on_replayed(sample(1, seq), 0.1)) << "a duplicate is not new";
    if (seq < 104) {
      EXPECT_TRUE(gap.on_replayed(sample(2, seq), 0.1));
    }
  }
  EXPECT_FALSE(gap.on_replayed(sample(2, 99), 0.1)) << "before the gap";
  EXPECT_FALSE(gap.on_replayed(sample(2, 105), 0.1)) << "after the gap";
  EXPECT_FALSE(gap.on_replayed(sample(3, 101), 0.1)) << "no such vessel";
  EXPECT_TRUE(gap.open());
  EXPECT_TRUE(gap.release_held().empty()) << "nothing is released while the gap is open";
  EXPECT_EQ(gap.samples_missing(), 1u);
  // vessel 2's tick 104 arrives live: it fills the gap
  EXPECT_EQ(gap.on_live(sample(2, 104), 0.2), Live::kRecord);
  EXPECT_FALSE(gap.open());
  EXPECT_FALSE(gap.gave_up());
  EXPECT_EQ(gap.samples_filled(), 10u);
  const std::vector<VesselTruth> held = gap.release_held();
  ASSERT_EQ(held.size(), 3u);
  EXPECT_EQ(held[0].vessel_id, 1);
  EXPECT_EQ(held[0].seq, 105u);
  EXPECT_EQ(held[1].vessel_id, 2);
  EXPECT_EQ(held[2].seq, 106u);
  EXPECT_EQ(gap.on_live(sample(1, 107), 0.3), Live::kRecord) << "closed: live samples pass";
}

TEST(TruthGapFiller, AsksAgainFromTheLowestMissingTickWhenNothingNewCame) {
  TruthGapFiller gap(1, 0);
  gap.on_live(sample(1, 10), 0.0);
  ASSERT_TRUE(gap.request_due(0.0, true).has_value());
  for (std::uint64_t seq = 0; seq < 4; ++seq) gap.on_replayed(sample(1, seq), 0.5);
  gap.on_replayed(sample(1, 7), 0.5);
  EXPECT_FALSE(gap.request_due(1.2, true).has_value()) << "progress 0.7 s ago";
  const auto again = gap.request_due(1.6, true);
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->id, 2u);
  EXPECT_EQ(again->first_seq, 4u);
  EXPECT_EQ(again->last_seq, 9u);
}

TEST(TruthGapFiller, GivesUpAfterRequestsThatBringNothingAndReleasesWhatItHeld) {
  TruthGapFiller gap(1, 0);
  gap.on_live(sample(1, 10), 0.0);
  double t = 0.0;
  int sent = 0;
  while (gap.open() && t < 100.0) {
    if (gap.request_due(t, true)) ++sent;
    t += 0.25;
  }
  EXPECT_FALSE(gap.open());
  EXPECT_TRUE(gap.gave_up());
  EXPECT_EQ(sent, TruthGapFiller::kMaxQuietRequests);
  EXPECT_EQ(gap.samples_missing(), 10u);
  EXPECT_EQ(gap.release_held().size(), 1u);
}

TEST(TruthGapFiller, GivesUpWhenThePlantsReplayIsNeverMatched) {
  TruthGapFiller gap(1, 0);
  gap.on_live(sample(1, 10), 2.0);
  EXPECT_FALSE(gap.request_due(2.0 + TruthGapFiller::kMatchTimeoutS - 0.1, false).has_value());
  EXPECT_TRUE(gap.open()) << "still within the match timeout";
  EXPECT_FALSE(gap.request_due(2.0 + TruthGapFiller::kMatchTimeoutS + 0.1, false).has_value());
  EXPECT_FALSE(gap.open());
  EXPECT_TRUE(gap.gave_up());
  EXPECT_EQ(gap.release_held().size(), 1u) << "the live sample held is handed back";
}

}  // namespace
}  // namespace flotilla::gateway
