// The plant's checkpoint: the state of the water (mission step and every vessel's pose and
// velocity), so that a plant process killed and started again resumes the world where it was
// rather than at the scenario's start. Written atomically (temporary file, rename: a kill at any
// moment leaves a whole file) but not fsynced: it guards against the plant's death, not a power
// cut, and it is written ten times a second from the plant's loop. Read back with every field
// checked (magic, version, size, CRC-32, the fleet's vessel ids, finite values).
//
// File format (little-endian): "FLOTPLT1", u32 version (1), u32 vessel count N, i64 step index,
// N x (i32 vessel id, 3 x f64 eta, 3 x f64 nu), u32 CRC-32 of all the bytes before it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/kinematics.hpp"

namespace flotilla {

struct PlantCheckpoint {
  long long step_index = 0;  // fine plant steps since the mission's start
  std::vector<std::int32_t> vessel_ids;
  std::vector<Pose> eta;
  std::vector<BodyVelocity> nu;
};

bool write_plant_checkpoint(const std::string& path, const PlantCheckpoint& checkpoint, std::string& error);

enum class PlantCheckpointRead { kOk, kMissing, kCorrupt };

// kOk fills `out`; kCorrupt: any check failed (`why` says which), including vessel ids that are
// not `vessel_ids` in that order.
PlantCheckpointRead read_plant_checkpoint(const std::string& path, const std::vector<std::int32_t>& vessel_ids,
                                          PlantCheckpoint& out, std::string& why);

}  // namespace flotilla
