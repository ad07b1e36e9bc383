#include "gateway/recording/startup_tracker.hpp"

#include <algorithm>
#include <utility>

namespace flotilla::gateway {

StartupTracker::StartupTracker(int vessel_count, std::vector<int> expected)
    : vessel_count_(std::max(vessel_count, 1)),
      expected_(std::move(expected)),
      neighbours_(static_cast<std::size_t>(vessel_count_), -1),
      truth_(static_cast<std::size_t>(vessel_count_), false) {
  if (expected_.empty()) expected_.assign(static_cast<std::size_t>(vessel_count_), vessel_count_ - 1);
  expected_.resize(static_cast<std::size_t>(vessel_count_), 0);
}

void StartupTracker::note_telemetry(std::int32_t vessel_id, std::uint16_t neighbour_count) {
  if (vessel_id < 1 || vessel_id > vessel_count_) return;
  neighbours_[static_cast<std::size_t>(vessel_id - 1)] = neighbour_count;
}

void StartupTracker::note_truth(std::int32_t vessel_id) {
  if (vessel_id < 1 || vessel_id > vessel_count_) return;
  truth_[static_cast<std::size_t>(vessel_id - 1)] = true;
}

int StartupTracker::vessels_up() const {
  int up = 0;
  for (std::size_t i = 0; i < neighbours_.size(); ++i) up += neighbours_[i] >= 0 && neighbours_[i] == expected_[i];
  return up;
}

int StartupTracker::vessels_heard() const {
  return static_cast<int>(std::count_if(neighbours_.begin(), neighbours_.end(), [](int n) { return n >= 0; }));
}

bool StartupTracker::plant_up() const {
  return std::all_of(truth_.begin(), truth_.end(), [](bool b) { return b; });
}

std::string StartupTracker::progress() const {
  std::string out = "vessels up " + std::to_string(vessels_up()) + "/" + std::to_string(vessel_count_) + ", ";
  if (plant_up()) return out + "plant up";
  const auto seen = std::count(truth_.begin(), truth_.end(), true);
  if (seen == 0) return out + "plant not up";
  return out + "plant: truth of " + std::to_string(seen) + "/" + std::to_string(vessel_count_) + " vessels";
}

std::string StartupTracker::missing() const {
  std::string out;
  const auto append = [&out](const std::string& part) { out += (out.empty() ? "" : "; ") + part; };
  for (int i = 0; i < vessel_count_; ++i) {
    const int n = neighbours_[static_cast<std::size_t>(i)];
    if (n < 0) {
      append("vessel " + std::to_string(i + 1) + ": no telemetry");
    } else if (n != expected_[static_cast<std::size_t>(i)]) {
      append("vessel " + std::to_string(i + 1) + ": sees " + std::to_string(n) + "/" +
             std::to_string(expected_[static_cast<std::size_t>(i)]) + " neighbours");
    }
  }
  std::string no_truth;
  for (int i = 0; i < vessel_count_; ++i) {
    if (!truth_[static_cast<std::size_t>(i)]) no_truth += (no_truth.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  if (!no_truth.empty()) {
    const bool none = std::none_of(truth_.begin(), truth_.end(), [](bool b) { return b; });
    append(none ? "plant: no truth at all" : "plant: no truth of vessel(s) " + no_truth);
  }
  return out.empty() ? "nothing" : out;
}

}  // namespace flotilla::gateway
