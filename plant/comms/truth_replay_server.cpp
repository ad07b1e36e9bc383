#include "plant/comms/truth_replay_server.hpp"

#include "common/fleet_capacity.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

namespace flotilla::plant {

using namespace eprosima::fastdds::dds;

namespace {
eprosima::fastrtps::Duration_t to_duration(double seconds) {
  const auto whole = static_cast<std::int32_t>(seconds);
  return {whole, static_cast<std::uint32_t>((seconds - whole) * 1e9)};
}
}  // namespace

TruthReplayServer::TruthReplayServer(DataReader* requests, DataWriter* replay, const TruthHistory<msg::PlantTruth>& history)
    : requests_reader_(requests), replay_writer_(replay), history_(history) {
  chunk_ticks_ = std::max<std::uint64_t>(1, kChunkSamples / std::max<std::size_t>(history_.vessel_count(), 1));
  chunk_.reserve(static_cast<std::size_t>(chunk_ticks_) * history_.vessel_count());
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "truth-replay");
}

void TruthReplayServer::stop() {
  if (!thread_.joinable()) return;
  stopping_.store(true);
  thread_.join();
}

void TruthReplayServer::run() {
  msg::TruthReplayRequest request;
  while (!stopping_.load()) {
    if (!requests_reader_->wait_for_unread_message(to_duration(0.1))) continue;
    if (take_newest(request)) serve(request);
  }
}

bool TruthReplayServer::take_newest(msg::TruthReplayRequest& out) {
  bool any = false;
  msg::TruthReplayRequest sample;
  SampleInfo info;
  while (requests_reader_->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    out = sample;
    any = true;
  }
  return any;
}

void TruthReplayServer::serve(msg::TruthReplayRequest request) {
  const auto started = std::chrono::steady_clock::now();
  std::uint64_t oldest = 0;
  std::uint64_t newest = 0;
  if (request.first_seq() > request.last_seq() || !history_.held_range(oldest, newest)) {
    spdlog::warn("truth replay request {} for ticks {}..{} refused: {}", request.request_id(), request.first_seq(),
                 request.last_seq(), request.first_seq() > request.last_seq() ? "an empty range" : "no truth yet");
    return;
  }
  const std::uint64_t first = std::max(request.first_seq(), oldest);
  const std::uint64_t last = std::min(request.last_seq(), newest);
  std::uint64_t sent = 0;
  for (std::uint64_t seq = first; seq <= last && !stopping_.load();) {
    if (requests_reader_->get_unread_count() > 0) {
      spdlog::info("truth replay request {} superseded at tick {}", request.request_id(), seq);
      break;
    }
    chunk_.clear();
    seq = history_.copy(seq, last, chunk_ticks_, chunk_);
    for (msg::PlantTruth& sample : chunk_) replay_writer_->write(&sample);
    sent += chunk_.size();
    replay_writer_->wait_for_acknowledgments(to_duration(kChunkAckTimeoutS));
  }
  requests_.fetch_add(1);
  samples_.fetch_add(sent);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  spdlog::info("truth replay request {}: ticks {}..{} asked, {}..{} held, {} samples sent in {:.3f} s",
               request.request_id(), request.first_seq(), request.last_seq(), first, last, sent, seconds);
}

}  // namespace flotilla::plant
