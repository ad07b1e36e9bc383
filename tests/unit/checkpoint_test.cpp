// Tests of the vessel's checkpoint (firmware/storage/checkpoint): a round trip; every corruption
// refused with its reason; and a writer SIGKILLed at random moments leaving either the previous or
// the new checkpoint, never a torn one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "firmware/storage/checkpoint.hpp"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

class CheckpointFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("flotilla-checkpoint-test-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    path_ = (dir_ / "vessel-3.ckpt").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  static VesselCheckpoint sample(double t) {
    VesselCheckpoint c;
    c.vessel_id = 3;
    c.stamp_s = t;
    for (int k = 0; k < kParameterCount; ++k) c.theta_hat(k) = t * 0.5 + k;
    return c;
  }
  std::vector<char> bytes() const {
    std::ifstream f(path_, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  void put_bytes(const std::vector<char>& b) const {
    std::ofstream f(path_, std::ios::binary | std::ios::trunc);
    f.write(b.data(), static_cast<std::streamsize>(b.size()));
  }

  fs::path dir_;
  std::string path_;
};

TEST_F(CheckpointFile, WhatIsWrittenIsReadBack) {
  std::string error, why;
  ASSERT_TRUE(write_checkpoint(path_, sample(12.5), error)) << error;
  VesselCheckpoint back;
  ASSERT_EQ(read_checkpoint(path_, 3, back, why), CheckpointRead::kOk) << why;
  EXPECT_EQ(back.vessel_id, 3);
  EXPECT_DOUBLE_EQ(back.stamp_s, 12.5);
  EXPECT_EQ(back.theta_hat, sample(12.5).theta_hat);
  EXPECT_FALSE(fs::exists(path_ + ".tmp"));
}

TEST_F(CheckpointFile, AMissingFileIsMissingNotCorrupt) {
  VesselCheckpoint back;
  std::string why;
  EXPECT_EQ(read_checkpoint(path_, 3, back, why), CheckpointRead::kMissing);
}

TEST_F(CheckpointFile, EveryCorruptionIsRefusedWithItsReason) {
  std::string error, why;
  ASSERT_TRUE(write_checkpoint(path_, sample(1.0), error));
  const std::vector<char> good = bytes();
  VesselCheckpoint back = sample(99.0);
  struct Case {
    const char* name;
    std::vector<char> file;
    const char* reason;
  };
  std::vector<char> flipped = good;
  flipped[40] = static_cast<char>(flipped[40] ^ 0x10);
  std::vector<char> magic = good;
  magic[0] = 'X';
  const std::vector<Case> cases = {
      {"truncated", std::vector<char>(good.begin(), good.begin() + 100), "bytes, not"},
      {"longer", [&] { auto b = good; b.push_back(0); return b; }(), "bytes, not"},
      {"empty", {}, "bytes, not"},
      {"one bit flipped", flipped, "CRC mismatch"},
      {"not a checkpoint", magic, "bad magic"},
  };
  for (const Case& c : cases) {
    put_bytes(c.file);
    EXPECT_EQ(read_checkpoint(path_, 3, back, why), CheckpointRead::kCorrupt) << c.name;
    EXPECT_NE(why.find(c.reason), std::string::npos) << c.name << ": " << why;
  }
  EXPECT_DOUBLE_EQ(back.stamp_s, 99.0) << "a refused file leaves the output alone";
  // another vessel's checkpoint, and non-finite values (with a valid CRC: written by the writer)
  ASSERT_TRUE(write_checkpoint(path_, sample(1.0), error));
  EXPECT_EQ(read_checkpoint(path_, 4, back, why), CheckpointRead::kCorrupt);
  EXPECT_NE(why.find("of vessel 3, not 4"), std::string::npos) << why;
  VesselCheckpoint nan = sample(1.0);
  nan.theta_hat(5) = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(write_checkpoint(path_, nan, error));
  EXPECT_EQ(read_checkpoint(path_, 3, back, why), CheckpointRead::kCorrupt);
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
}

TEST_F(CheckpointFile, AWriterKilledAtAnyMomentLeavesAWholeCheckpoint) {
  // GIVEN a first checkpoint, and a child process that rewrites it as fast as it can
  std::string error, why;
  ASSERT_TRUE(write_checkpoint(path_, sample(0.0), error));
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> wait_us(0, 3000);
  for (int round = 0; round < 40; ++round) {
    const double round_start_s = round * 1000.0;
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      std::string e;
      for (int k = 1;; ++k) write_checkpoint(path_, sample(round_start_s + k), e);
    }
    // WHEN, once the child has replaced the file at least once (so that it is writing, not still
    // starting), it is SIGKILLed at a random moment
    VesselCheckpoint seen;
    bool writing = false;
    for (int poll = 0; poll < 20000 && !writing; ++poll) {
      writing = read_checkpoint(path_, 3, seen, why) == CheckpointRead::kOk && seen.stamp_s > round_start_s;
      if (!writing) std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(wait_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(writing) << "round " << round << ": the child wrote no checkpoint within 2 s";
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "round " << round;
    // THEN what is on disk is a whole checkpoint written by this round's child (at least as new as
    // the one seen before the kill), never a torn file nor an older one
    VesselCheckpoint back;
    ASSERT_EQ(read_checkpoint(path_, 3, back, why), CheckpointRead::kOk) << "round " << round << ": " << why;
    EXPECT_GE(back.stamp_s, seen.stamp_s) << "round " << round;
    EXPECT_EQ(back.theta_hat, sample(back.stamp_s).theta_hat) << "round " << round;
  }
}

}  // namespace
}  // namespace flotilla
