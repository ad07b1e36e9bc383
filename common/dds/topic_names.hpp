// The fleet's topic and partition names (idl/README.md is the table), without Fast DDS, so that
// flotilla-fleet-constants exports them to the Python side (the DDS Security permissions of
// tools/security are written from them) from this one definition.
#pragma once

namespace flotilla::dds {

inline constexpr const char* kSensorTopicPrefix = "flotilla/sensor/vessel_";      // + id: plant -> vessel i
inline constexpr const char* kActuatorTopicPrefix = "flotilla/actuator/vessel_";  // + id: vessel i -> plant
inline constexpr const char* kNavTopic = "flotilla/nav";                // vessel -> neighbours, gateway
inline constexpr const char* kFormationTopic = "flotilla/formation";    // gateway -> fleet
inline constexpr const char* kTelemetryTopic = "flotilla/telemetry";    // vessel -> gateway
inline constexpr const char* kTruthTopic = "flotilla/truth";            // plant -> gateway
inline constexpr const char* kTruthReplayRequestTopic = "flotilla/truth_replay_request";  // gateway -> plant
inline constexpr const char* kTruthReplayTopic = "flotilla/truth_replay";  // plant -> gateway, as asked
inline constexpr const char* kPingTopic = "flotilla/pingpong/ping";     // flotilla-dds-pingpong, ping -> pong
inline constexpr const char* kPongTopic = "flotilla/pingpong/pong";     // pong -> ping

inline constexpr const char* kVesselPartitionPrefix = "vessel_";  // + id: the publisher partition of vessel i
inline constexpr const char* kAnyVesselPartition = "vessel_*";
inline constexpr const char* kNoVesselPartition = "vessel_none";  // matches no vessel's publisher
inline constexpr const char* kPlantPartition = "plant";
inline constexpr const char* kGatewayPartition = "gateway";
inline constexpr const char* kPingPartition = "ping";
inline constexpr const char* kPongPartition = "pong";

}  // namespace flotilla::dds
