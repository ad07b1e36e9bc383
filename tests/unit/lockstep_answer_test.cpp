// The vessel's answer when the lockstep plant asks again for a tick (firmware/comms/lockstep_answer.hpp).
#include <gtest/gtest.h>

#include "firmware/comms/lockstep_answer.hpp"

namespace {

using flotilla::LockstepAnswer;
constexpr std::int64_t kS = 1'000'000'000;

TEST(LockstepAnswer, TheAnsweredTickGoesAgainOnceTheGraceIsOver) {
  LockstepAnswer answer;
  answer.on_sent(390, 10 * kS);
  EXPECT_FALSE(answer.send_again(390, 10 * kS + LockstepAnswer::kGraceNs - 1));  // crossed the answer
  EXPECT_TRUE(answer.send_again(390, 11 * kS));
  EXPECT_FALSE(answer.send_again(390, 11 * kS + 1));  // the grace restarts from the second answer
  EXPECT_TRUE(answer.send_again(390, 12 * kS));
}

TEST(LockstepAnswer, AnotherTickOrNoAnswerSendsNothing) {
  LockstepAnswer answer;
  EXPECT_FALSE(answer.send_again(0, 5 * kS));  // nothing answered yet
  answer.on_sent(389, 0);
  EXPECT_FALSE(answer.send_again(390, 5 * kS));  // tick 390 not answered yet: its answer follows
  EXPECT_FALSE(answer.send_again(388, 5 * kS));
  answer.forget();  // a waiting vessel's command answers no tick
  EXPECT_FALSE(answer.send_again(389, 5 * kS));
}

}  // namespace
