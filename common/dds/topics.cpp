#include "common/dds/topics.hpp"

namespace flotilla::dds {

using namespace eprosima::fastdds::dds;

std::string sensor_topic_name(std::int32_t vessel_id) { return "flotilla/sensor/vessel_" + std::to_string(vessel_id); }
std::string actuator_topic_name(std::int32_t vessel_id) { return "flotilla/actuator/vessel_" + std::to_string(vessel_id); }
std::string vessel_partition(std::int32_t vessel_id) { return "vessel_" + std::to_string(vessel_id); }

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

namespace {
template <typename Qos>
Qos configure(Qos qos, ReliabilityQosPolicyKind reliability, DurabilityQosPolicyKind durability, std::int32_t depth) {
  qos.reliability().kind = reliability;
  qos.durability().kind = durability;
  qos.history().kind = KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.data_sharing().off();  // data sharing would bypass the chosen transport
  return qos;
}
}  // namespace

DataWriterQos state_writer_qos(bool lockstep) {
  return lockstep ? configure(DATAWRITER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 8)
                  : configure(DATAWRITER_QOS_DEFAULT, BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 1);
}
DataReaderQos state_reader_qos(bool lockstep) {
  return lockstep ? configure(DATAREADER_QOS_DEFAULT, RELIABLE_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 8)
                  : configure(DATAREADER_QOS_DEFAULT, BEST_EFFORT_RELIABILITY_QOS, VOLATILE_DURABILITY_QOS, 1);
}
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

}  // namespace flotilla::dds
