// Topic names, partitions and QoS of the fleet (idl/README.md is the table). Per-vessel topics
// and per-vessel publisher partitions are chosen so that DDS Security permissions can later say
// "vessel 3 may write only vessel 3's data".
#pragma once

#include <cstdint>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <string>

#include "common/dds/topic_names.hpp"

namespace flotilla::dds {

std::string sensor_topic_name(std::int32_t vessel_id);    // plant -> vessel i
std::string actuator_topic_name(std::int32_t vessel_id);  // vessel i -> plant

std::string vessel_partition(std::int32_t vessel_id);  // "vessel_3": the publisher partition of vessel 3

eprosima::fastdds::dds::PublisherQos publisher_qos(const std::string& partition);
eprosima::fastdds::dds::SubscriberQos subscriber_qos(const std::string& partition);
// A vessel's subscriber of its neighbours' NavState: the partitions of the fleet's other vessels
// (vessel_1 .. vessel_N but its own), so that its own NavState writer does not match its reader.
// Matched, every write was delivered to it in the writer's thread and woke the receive thread
// once a tick for a sample it threw away (paper fleet, 30 s lockstep, 8 runs each, alternating,
// 2026-12-25: 1.73-3.60 s, median 2.03 s, against 1.88-3.50 s, median 2.20 s).
eprosima::fastdds::dds::SubscriberQos other_vessels_subscriber_qos(std::int32_t own_id, std::int32_t vessel_count);

// States (SensorState, ActuatorCommand, NavState): best effort, writers keep last 1, readers 8,
// in real time; in lockstep, where a lost sample would stall the tick, reliable (8 / 32), the
// writer announcing what it holds every kLockstepStateHeartbeatNs and not with each sample.
// Fast DDS adds a heartbeat to every write once a keep-last history is full, and every reader
// answers each with an acknowledgement: two messages a sample. Without them, and with the
// gateway's NavState reader below, a 4-vessel lockstep run took 1.80-2.08 s for 30 s against
// 2.04-2.41 s (6 runs each, alternating, 2026-12-25); a lost sample is asked for within a heartbeat.
inline constexpr std::uint32_t kLockstepStateHeartbeatNs = 100'000'000;
// After sending a sample a writer ignores NACKs of it this long. Fast DDS's default, 0, restarts
// a timer per sample per reliable reader, each a wake-up of the participant's event thread: 2.45
// a tick per vessel in the paper fleet, 0.6 with 20 ms. A lost sample is asked for after the
// writer's next heartbeat, so its repair waits at most one heartbeat longer.
inline constexpr std::uint32_t kLockstepNackSuppressionNs = 50'000'000;
eprosima::fastdds::dds::DataWriterQos state_writer_qos(bool lockstep);
// A vessel's NavState writer: state_writer_qos, with room for every reader's neighbourhood filter.
eprosima::fastdds::dds::DataWriterQos nav_writer_qos(bool lockstep);
eprosima::fastdds::dds::DataReaderQos state_reader_qos(bool lockstep);
// The gateway's NavState reader: best effort in either clock. The shore side shows the newest
// state of each vessel and takes no part in a tick; reliable, it acknowledged every sample of
// every vessel.
eprosima::fastdds::dds::DataReaderQos shore_nav_reader_qos();
// FormationCommand: reliable, transient local, keep last 1 (a late joiner gets the mission).
eprosima::fastdds::dds::DataWriterQos formation_writer_qos();
eprosima::fastdds::dds::DataReaderQos formation_reader_qos();
// Telemetry: reliable, keep last `depth` (recorded, so not to be lost).
eprosima::fastdds::dds::DataWriterQos record_writer_qos(std::int32_t depth);
eprosima::fastdds::dds::DataReaderQos record_reader_qos(std::int32_t depth);
// PlantTruth, live and replayed: reliable, volatile. Real time: keep last kTruthDepth per vessel
// at both ends, a heartbeat every 100 ms (a sample lost at a reader's join is repaired within
// one). Lockstep, which must not lose a tick: the plant's writer keeps all, kTruthDepth per
// vessel, with a heartbeat every kLockstepTruthHeartbeatNs: its write of a vessel's sample waits
// (kTruthWriteBlockingMs a try) while the oldest held one is unacknowledged, so a repair is never
// of a sample already gone. The gateway's reader keeps the last kLockstepTruthReaderDepth per
// vessel: its acknowledgement says received, not taken, so this depth is the gateway's slack. It
// took its truth 0.1-1.4 s apart in a loaded 32-vessel start; with kTruthDepth there, the reader
// dropped the oldest untaken ticks (tick 7 came after tick 5), and a CI run of 32 vessels on four
// hosts recorded tick 0 from the plant's waiting repeat. A reader that keeps all would refuse
// instead, but Fast DDS 2.9.1 then never delivered the refused samples, even once taken room for
// them (tried as in truth_flow_control_test: ticks 0-255, then nothing in 20 s). A gateway
// that rejoins after a loss asks the plant for the ticks it missed (TruthReplayRequest, reliable,
// keep last 8) and gets them on flotilla/truth_replay, beside the live ticks rather than ahead of
// them: a transient-local history handed over at the join held the live ticks behind it, and when
// part of it was lost (a sample sent before the reader's keys arrived, under DDS Security) Fast
// DDS 2.9.1 rescanned the whole held-back history on every take and the gateway never caught up.
inline constexpr std::int32_t kTruthDepth = 256;
inline constexpr std::uint32_t kLockstepTruthHeartbeatNs = 20'000'000;
inline constexpr std::int32_t kTruthWriteBlockingMs = 10;
inline constexpr std::int32_t kLockstepTruthReaderDepth = 4096;
eprosima::fastdds::dds::DataWriterQos truth_writer_qos(bool lockstep);
eprosima::fastdds::dds::DataReaderQos truth_reader_qos(bool lockstep);
// The replay itself (flotilla/truth_replay): as the live truth, keep last kReplayDepth per vessel
// at both ends. The plant writes a chunk, waits at most briefly for its acknowledgements (a dead
// gateway's reader stays matched until its lease ends) and goes on, so its history is the slack
// for a gateway that acknowledges slowly: with kTruthDepth a 16-vessel gateway rejoining under DDS
// Security had 46,252 replayed samples overwritten before it acknowledged them (Fast DDS's
// sample-lost count) and gave up on 16,858 of its 22,512 missed samples.
inline constexpr std::int32_t kReplayDepth = 1024;
// Its heartbeat: the plant waits for each chunk's acknowledgements, which a heartbeat asks for,
// and a hole in the in-order delivery is repaired one heartbeat later.
inline constexpr std::uint32_t kReplayHeartbeatNs = 20'000'000;
eprosima::fastdds::dds::DataWriterQos replay_writer_qos();
eprosima::fastdds::dds::DataReaderQos replay_reader_qos();
eprosima::fastdds::dds::DataWriterQos replay_request_writer_qos();
eprosima::fastdds::dds::DataReaderQos replay_request_reader_qos();
// The ticks of truth the plant keeps for replay: 256, or the timeline's longest gateway outage
// (longest_gateway_outage_s) plus kTruthHistoryMarginS (the restarted gateway's start and
// discovery) at the control rate, whichever is more.
inline constexpr double kTruthHistoryMarginS = 10.0;
std::int32_t truth_history_depth(double longest_gateway_outage_s, double control_rate_hz);

// Registers the type (once per participant) and creates or finds the topic; nullptr on failure.
template <typename PubSubType>
eprosima::fastdds::dds::Topic* make_topic(eprosima::fastdds::dds::DomainParticipant* participant,
                                          const std::string& name) {
  using namespace eprosima::fastdds::dds;
  TypeSupport type(new PubSubType());
  if (participant->find_type(type.get_type_name()).empty()) {
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) return nullptr;
  }
  if (TopicDescription* existing = participant->lookup_topicdescription(name)) {
    return dynamic_cast<Topic*>(existing);
  }
  return participant->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
}

}  // namespace flotilla::dds
