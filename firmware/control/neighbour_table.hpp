// The fixed-capacity table of a vessel's neighbours as the control law sees them: each entry's
// pose, velocity, formation offset and the time its state was measured. Filled by the comms
// layer (or by the offline reproduction); read by the controller. No heap.
#pragma once

#include <array>
#include <cstdint>

#include "common/fleet_capacity.hpp"
#include "model/kinematics.hpp"

namespace flotilla {

// Compile-time capacity: kMaxNeighbours (common/fleet_capacity.hpp), a fleet of up to kMaxVessels.

struct NeighbourEntry {
  std::int32_t vessel_id = 0;
  Pose eta = Pose::Zero();
  BodyVelocity nu = BodyVelocity::Zero();
  Vector2 offset_m = Vector2::Zero();  // the neighbour's formation offset l_j
  double stamp_s = 0.0;                // when its state was measured
  // A silent neighbour kept for collision avoidance only (its state predicted or held by the
  // executive): the controller applies to it only the local potential of
  // ControllerConfig::obstacle_radius_m, which repels within that radius and never attracts.
  bool obstacle_only = false;
};

class NeighbourTable {
 public:
  void clear() noexcept { count_ = 0; }

  // Inserts or replaces the entry for entry.vessel_id. False if the table is full.
  bool upsert(const NeighbourEntry& entry) noexcept {
    for (int k = 0; k < count_; ++k) {
      if (entries_[static_cast<std::size_t>(k)].vessel_id == entry.vessel_id) {
        entries_[static_cast<std::size_t>(k)] = entry;
        return true;
      }
    }
    if (count_ >= kMaxNeighbours) return false;
    entries_[static_cast<std::size_t>(count_++)] = entry;
    return true;
  }

  // Removes the entry of vessel_id; false if there was none.
  bool remove(std::int32_t vessel_id) noexcept {
    for (int k = 0; k < count_; ++k) {
      if (entries_[static_cast<std::size_t>(k)].vessel_id == vessel_id) {
        entries_[static_cast<std::size_t>(k)] = entries_[static_cast<std::size_t>(count_ - 1)];
        --count_;
        return true;
      }
    }
    return false;
  }

  int size() const noexcept { return count_; }
  const NeighbourEntry& operator[](int k) const noexcept { return entries_[static_cast<std::size_t>(k)]; }

 private:
  std::array<NeighbourEntry, kMaxNeighbours> entries_{};
  int count_ = 0;
};

}  // namespace flotilla
