// The vessel's checkpoint: its adaptation state (Theta_hat), kept on disk so that a
// restarted vessel computer resumes with what it had learnt. Written atomically (a temporary
// file, fsync, rename, fsync of the folder), so a kill at any moment leaves either the previous
// checkpoint or the new one, never a torn file; read back with every field checked (magic,
// version, size, CRC-32, vessel id, finite values). No DDS, no logging: errors are returned.
//
// File format (little-endian, 176 bytes): "FLOTCKP1", u32 version (1), i32 vessel id, f64 mission
// time (s), 19 x f64 Theta_hat, u32 CRC-32 of all the bytes before it. (The mission itself comes
// back from the gateway's transient-local FormationCommand.)
#pragma once

#include <cstdint>
#include <string>

#include "model/cybership_model.hpp"

namespace flotilla {

struct VesselCheckpoint {
  std::int32_t vessel_id = 0;
  double stamp_s = 0.0;  // mission time of the step that produced theta_hat
  ParameterVector theta_hat = ParameterVector::Zero();
};

enum class CheckpointRead { kOk, kMissing, kCorrupt };

// False with the reason in `error` (the previous checkpoint, if any, is left as it was).
bool write_checkpoint(const std::string& path, const VesselCheckpoint& checkpoint, std::string& error);

// kOk fills `out`; kMissing: no file; kCorrupt: a file that fails any check (`why` says which),
// or one of another vessel.
CheckpointRead read_checkpoint(const std::string& path, std::int32_t vessel_id, VesselCheckpoint& out,
                               std::string& why);

}  // namespace flotilla
