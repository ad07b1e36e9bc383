#include "common/dds/topics.hpp"

#include "common/fleet_capacity.hpp"

#include <algorithm>
#include <cmath>

namespace flotilla::dds {

using namespace eprosima::fastdds::dds;

std::string sensor_topic_name(std::int32_t vessel_id) { return kSensorTopicPrefix + std::to_string(vessel_id); }
std::string actuator_topic_name(std::int32_t vessel_id) { return kActuatorTopicPrefix + std::to_string(vessel_id); }
std::string vessel_partition(std::int32_t vessel_id) { return kVesselPartitionPrefix + std::to_string(vessel_id); }

PublisherQos publisher_qos(const std::string& partition) {
  PublisherQos qos = PUBLISHER_QOS_DEFAULT;
  qos.partition().push_back(partition.c_str());
  return qos;
}

SubscriberQos subscriber_qos(const std::string& partition) {
  SubscriberQos qos = SUBSCRIBER_QOS_DEFAULT;
  qos.partition().push_back(partition.c_str());
  return qos;
}

SubscriberQos other_vessels_subscriber_qos(std::int32_t own_id, std::int32_t vessel_count) {
  SubscriberQos qos = SUBSCRIBER_QOS_DEFAULT;
  for (std::int32_t id = 1; id <= vessel_count; ++id)
    if (id != own_id) qos.partition().push_back(vessel_partition(id).c_str());
  if (qos.partition().empty()) qos.partition().push_back(kNoVesselPartition);  // a fleet of one
  return qos;
}

namespace {
// Every vessel id plus room for test tools that publish under other ids.
constexpr std::int32_t kMaxKeyedInstances = kMaxVessels + 8;

template <typename Qos>
Qos configure(Qos qos, ReliabilityQosPolicyKind reliability, DurabilityQosPolicyKind durability, std::int32_t depth) {
  qos.reliability().kind = reliability;
  qos.durability().kind = durability;
  qos.history().kind = KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  // One instance per vessel on the keyed topics: Fast DDS's default allows only 10.
  qos.resource_limits().max_instances = kMaxKeyedInstances;
  qos.resource_limits().max_samples_per_instance = depth;
  qos.resource_limits().max_samples = depth * kMaxKeyedInstances;
  qos.data_sharing().off();  // data sharing would bypass the chosen transport
  return qos;
}
}  // namespace

DataWriterQos state_writer_qos(bool lockstep) {
  if (!lockstep) return configure(DATAWRITER_QOS_DEFAULT, BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 1);
  DataWriterQos qos = configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 8);
  qos.reliable_writer_qos().disable_heartbeat_piggyback = true;
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kLockstepStateHeartbeatNs);
  qos.reliable_writer_qos().times.nackSupressionDuration = eprosima::fastrtps::Duration_t(0, kLockstepNackSuppressionNs);
  return qos;
}
DataWriterQos nav_writer_qos(bool lockstep) {
  DataWriterQos qos = state_writer_qos(lockstep);
  // Writer-side filtering of every reader's neighbourhood filter (firmware/comms/nearby_nav_filter.hpp):
  // Fast DDS's default keeps at most 32 readers' filters, and a reader beyond them is sent everything.
  qos.writer_resource_limits().reader_filters_allocation =
      eprosima::fastrtps::ResourceLimitedContainerConfig(0u, static_cast<std::size_t>(kMaxKeyedInstances), 1u);
  return qos;
}
// Readers keep more than the writers send between two takes, so that a burst of forged samples
// under a real vessel's key cannot push the real one out before validation has seen it.
DataReaderQos state_reader_qos(bool lockstep) {
  return lockstep ? configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 32)
                  : configure(DATAREADER_QOS_DEFAULT, BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 8);
}
DataReaderQos shore_nav_reader_qos() { return state_reader_qos(false); }
DataWriterQos formation_writer_qos() {
  return configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS, 1);
}
DataReaderQos formation_reader_qos() {
  return configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, TRANSIENT_LOCAL_DURABILITY_QOS, 1);
}
DataWriterQos record_writer_qos(std::int32_t depth) {
  return configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, depth);
}
DataReaderQos record_reader_qos(std::int32_t depth) {
  return configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, depth);
}
DataWriterQos truth_writer_qos(bool lockstep) {
  DataWriterQos qos = configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, kTruthDepth);
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  if (lockstep) {
    qos.history().kind = KEEP_ALL_HISTORY_QOS;
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kLockstepTruthHeartbeatNs);
    qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, kTruthWriteBlockingMs * 1'000'000);
  }
  return qos;
}
DataReaderQos truth_reader_qos(bool lockstep) {
  return configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS,
                   lockstep ? kLockstepTruthReaderDepth : kTruthDepth);
}
DataWriterQos replay_writer_qos() {
  DataWriterQos qos = configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, kReplayDepth);
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, kReplayHeartbeatNs);
  return qos;
}
DataReaderQos replay_reader_qos() {
  return configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, kReplayDepth);
}
DataWriterQos replay_request_writer_qos() { return record_writer_qos(8); }
DataReaderQos replay_request_reader_qos() { return record_reader_qos(8); }
std::int32_t truth_history_depth(double outage_s, double control_rate_hz) {
  constexpr std::int32_t kMinimum = 256;
  if (outage_s <= 0.0) return kMinimum;
  const double ticks = std::ceil((outage_s + kTruthHistoryMarginS) * control_rate_hz);
  return std::max(kMinimum, static_cast<std::int32_t>(std::min(ticks, 1.0e6)));
}

}  // namespace flotilla::dds
