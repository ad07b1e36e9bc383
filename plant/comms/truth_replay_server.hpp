// Serves a rejoining gateway the ground truth it missed: takes its TruthReplayRequests
// (flotilla/truth_replay_request) and writes the ticks asked for, from the plant's TruthHistory,
// on flotilla/truth_replay, about kChunkSamples samples (whole ticks) at a time, each chunk
// acknowledged (or kChunkAckTimeoutS passed) before the next, so that the replay never outruns the
// gateway's reader nor delays the live truth (a thread of its own). Chunks of 64 ticks (1,024
// samples with 16 vessels) outran a gateway under DDS Security: its reliable reader, which
// delivers in order, had holes to wait for, and the writer overwrote samples it had not
// acknowledged (dds::kReplayDepth). The wait is short because it is for every matched reader,
// and the dead gateway's stays matched until its lease ends (a 1 s wait made a 4 s outage's
// replay take 5.4 s instead of about 1). A newer request replaces the one being served. Ticks no longer held are not sent: the gateway counts them missing.
#pragma once

#include <atomic>
#include <cstdint>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <thread>
#include <vector>

#include "flotilla.h"
#include "plant/comms/truth_history.hpp"

namespace flotilla::plant {

class TruthReplayServer {
 public:
  static constexpr std::uint64_t kChunkSamples = 512;  // at least one tick of every vessel
  static constexpr double kChunkAckTimeoutS = 0.2;

  TruthReplayServer(eprosima::fastdds::dds::DataReader* requests, eprosima::fastdds::dds::DataWriter* replay,
                    const TruthHistory<msg::PlantTruth>& history);
  ~TruthReplayServer() { stop(); }
  TruthReplayServer(const TruthReplayServer&) = delete;
  TruthReplayServer& operator=(const TruthReplayServer&) = delete;

  void stop();  // idempotent; before the reader and writer are destroyed

  std::uint64_t requests_served() const noexcept { return requests_.load(); }
  std::uint64_t samples_replayed() const noexcept { return samples_.load(); }

 private:
  void run();
  bool take_newest(msg::TruthReplayRequest& out);  // the newest waiting request, if any
  void serve(msg::TruthReplayRequest request);

  eprosima::fastdds::dds::DataReader* requests_reader_;
  eprosima::fastdds::dds::DataWriter* replay_writer_;
  const TruthHistory<msg::PlantTruth>& history_;
  std::vector<msg::PlantTruth> chunk_;
  std::uint64_t chunk_ticks_ = 1;  // kChunkSamples / vessels, at least 1
  std::atomic<bool> stopping_{false};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> samples_{0};
  std::thread thread_;
};

}  // namespace flotilla::plant
