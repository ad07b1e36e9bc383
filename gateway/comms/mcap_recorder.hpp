// The gateway's MCAP recording (`--mcap FILE`, gateway/README.md): every DDS sample the gateway
// takes or writes, as the CDR bytes Fast DDS puts on the wire (encapsulation header first),
// one channel per topic, each with the OMG IDL schema of its type (the whole of idl/flotilla.idl,
// encoding "omgidl", message encoding "cdr"), so that Foxglove decodes them without our code.
// log_time: when the gateway took the sample (CLOCK_REALTIME); publish_time: the writer's source
// timestamp. One thread (the gateway's main loop) uses it.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "common/mcap/mcap_writer.hpp"

namespace eprosima::fastdds::dds {
class TopicDataType;
}  // namespace eprosima::fastdds::dds

namespace eprosima::fastrtps::rtps {
struct SerializedPayload_t;
}  // namespace eprosima::fastrtps::rtps

namespace flotilla::gateway {

enum class RecordedTopic : std::uint8_t { kFormation, kTruth, kTruthReplay, kTelemetry, kNav };
inline constexpr std::size_t kRecordedTopics = 5;

class McapRecorder {
 public:
  // nullptr with the reason in `error` if `path` cannot be created.
  static std::unique_ptr<McapRecorder> open(const std::string& path, std::string& error);
  ~McapRecorder();
  McapRecorder(const McapRecorder&) = delete;
  McapRecorder& operator=(const McapRecorder&) = delete;

  // `sample`: the topic's generated type (msg::NavState for kNav, ...). publish_time_ns < 0: unknown (now).
  void record(RecordedTopic topic, const void* sample, std::int64_t publish_time_ns);
  // Writes the summary and closes; false with the reason in `error`.
  bool close(std::string& error);

  std::uint64_t count(RecordedTopic topic) const;
  std::uint64_t failures() const { return failures_; }  // samples that could not be serialized or written
  // "flotilla/nav 12079, flotilla/telemetry 603, ...": messages per topic, in channel order.
  std::string counts_text() const;
  const std::string& path() const { return path_; }

 private:
  McapRecorder();

  struct Channel {
    std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type;
    const char* topic = "";
    std::uint16_t id = 0;
    std::uint32_t sequence = 0;
  };

  mcap::Writer writer_;
  std::string path_;
  std::array<Channel, kRecordedTopics> channels_;
  std::unique_ptr<eprosima::fastrtps::rtps::SerializedPayload_t> payload_;
  std::uint64_t failures_ = 0;
};

}  // namespace flotilla::gateway
