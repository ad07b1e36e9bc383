#include "gateway/comms/mcap_recorder.hpp"

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <algorithm>
#include <chrono>

#include "common/dds/topic_names.hpp"
#include "flotillaPubSubTypes.h"
#include "idl/idl_text.hpp"

namespace flotilla::gateway {
namespace {

using eprosima::fastdds::dds::TopicDataType;

struct TopicSpec {
  RecordedTopic topic;
  const char* name;
  const char* type_name;  // the IDL's fully qualified name: the schema's
  const char* partition;
};

constexpr TopicSpec kSpecs[kRecordedTopics] = {
    {RecordedTopic::kFormation, dds::kFormationTopic, "flotilla::msg::FormationCommand", dds::kGatewayPartition},
    {RecordedTopic::kTruth, dds::kTruthTopic, "flotilla::msg::PlantTruth", dds::kPlantPartition},
    {RecordedTopic::kTruthReplay, dds::kTruthReplayTopic, "flotilla::msg::PlantTruth", dds::kPlantPartition},
    {RecordedTopic::kTelemetry, dds::kTelemetryTopic, "flotilla::msg::Telemetry", dds::kAnyVesselPartition},
    {RecordedTopic::kNav, dds::kNavTopic, "flotilla::msg::NavState", dds::kAnyVesselPartition},
};

std::unique_ptr<TopicDataType> type_of(RecordedTopic topic) {
  switch (topic) {
    case RecordedTopic::kFormation: return std::make_unique<msg::FormationCommandPubSubType>();
    case RecordedTopic::kTruth:
    case RecordedTopic::kTruthReplay: return std::make_unique<msg::PlantTruthPubSubType>();
    case RecordedTopic::kTelemetry: return std::make_unique<msg::TelemetryPubSubType>();
    case RecordedTopic::kNav: return std::make_unique<msg::NavStatePubSubType>();
  }
  return nullptr;
}

std::uint64_t realtime_ns() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

}  // namespace

McapRecorder::McapRecorder() = default;
McapRecorder::~McapRecorder() = default;

std::unique_ptr<McapRecorder> McapRecorder::open(const std::string& path, std::string& error) {
  std::unique_ptr<McapRecorder> r(new McapRecorder());
  if (!r->writer_.open(path, mcap::WriterOptions{}, error)) return nullptr;
  r->path_ = path;
  std::uint32_t largest = 0;
  std::vector<std::pair<std::string, std::uint16_t>> schemas;  // type name -> schema id
  for (const TopicSpec& spec : kSpecs) {
    Channel& c = r->channels_[static_cast<std::size_t>(spec.topic)];
    c.type = type_of(spec.topic);
    c.topic = spec.name;
    largest = std::max(largest, c.type->m_typeSize);
    auto known = std::find_if(schemas.begin(), schemas.end(), [&](const auto& s) { return s.first == spec.type_name; });
    if (known == schemas.end()) {
      schemas.emplace_back(spec.type_name, r->writer_.add_schema(spec.type_name, "omgidl", msg::kIdlText));
      known = schemas.end() - 1;
    }
    c.id = r->writer_.add_channel(known->second, spec.name, "cdr", {{"partition", spec.partition}});
  }
  r->payload_ = std::make_unique<eprosima::fastrtps::rtps::SerializedPayload_t>(largest);
  return r;
}

void McapRecorder::record(RecordedTopic topic, const void* sample, std::int64_t publish_time_ns) {
  Channel& c = channels_[static_cast<std::size_t>(topic)];
  payload_->length = 0;
  payload_->pos = 0;
  // serialize() takes a non-const pointer but only reads the sample.
  if (!c.type->serialize(const_cast<void*>(sample), payload_.get())) {
    ++failures_;
    return;
  }
  const std::uint64_t now = realtime_ns();
  const std::uint64_t published = publish_time_ns < 0 ? now : static_cast<std::uint64_t>(publish_time_ns);
  if (!writer_.write(c.id, ++c.sequence, now, published, payload_->data, payload_->length)) ++failures_;
}

bool McapRecorder::close(std::string& error) { return writer_.close(error); }

std::uint64_t McapRecorder::count(RecordedTopic topic) const {
  return writer_.messages(channels_[static_cast<std::size_t>(topic)].id);
}

std::string McapRecorder::counts_text() const {
  std::string out;
  for (const TopicSpec& spec : kSpecs) {
    out += (out.empty() ? "" : ", ") + std::string(spec.name) + " " + std::to_string(count(spec.topic));
  }
  return out;
}

}  // namespace flotilla::gateway
