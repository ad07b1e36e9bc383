#include "firmware/storage/durable_writer.hpp"

#include <pthread.h>
#include <sched.h>

namespace flotilla {

struct DurableWriter::FileSink final : record::ByteSink {
  explicit FileSink(std::FILE* f) : file(f) {}
  bool write(const void* data, std::size_t size) noexcept override { return std::fwrite(data, 1, size, file) == size; }
  std::FILE* file;
};

namespace {
// The writer thread wakes this often when nothing posts to it (the ring is drained on each wake).
constexpr std::int64_t kDrainPeriodNs = 20'000'000;
}  // namespace

DurableWriter::DurableWriter(TickRecordRing& ring, std::string record_path, std::string checkpoint_path)
    : ring_(ring),
      record_path_(std::move(record_path)),
      checkpoint_path_(std::move(checkpoint_path)),
      entry_(std::make_unique<record::TickEntry>()) {}

DurableWriter::~DurableWriter() { stop(); }

bool DurableWriter::start(const ExecutiveConfig& config, std::string& error) {
  if (!record_path_.empty()) {
    record_ = std::fopen(record_path_.c_str(), "wb");
    if (record_ == nullptr) {
      error = "cannot open the tick record " + record_path_;
      return false;
    }
    std::setvbuf(record_, nullptr, _IOFBF, 1 << 16);
    sink_ = new FileSink(record_);
    record::RecordWriter writer(*sink_);
    if (!writer.begin(record::StreamKind::kTicks, config) || std::fflush(record_) != 0) {
      error = "cannot write the tick record's header to " + record_path_;
      return false;
    }
  }
  running_ = true;
  thread_ = std::thread([this] { run(); });
  pthread_setname_np(thread_.native_handle(), "record-writer");
  return true;
}

void DurableWriter::post_checkpoint(const VesselCheckpoint& checkpoint) noexcept {
  checkpoint_.write(checkpoint);
  wake_.post();
}

// Takes the mission changes up to `version`; false if that one was lost (its ring was full).
bool DurableWriter::take_missions_up_to(std::uint32_t version) {
  while (mission_version_ != version) {
    const MissionChange* change = ring_.missions.front();
    if (change == nullptr || change->version > version) return false;
    entry_->inputs.mission = change->mission;
    mission_version_ = change->version;
    ring_.missions.pop_front();
  }
  return true;
}

// Encodes every step in the ring as a TickEntry with its mission; a jump in the tick index is a
// gap (the ring was full, or the step's mission was lost: the step is left out).
void DurableWriter::drain() {
  if (sink_ == nullptr) {  // no record: keep the rings empty
    while (ring_.steps.front() != nullptr) ring_.steps.pop_front();
    while (ring_.missions.front() != nullptr) ring_.missions.pop_front();
    return;
  }
  record::RecordWriter writer(*sink_);
  bool wrote = false;
  for (const RecordedStep* step = ring_.steps.front(); step != nullptr; step = ring_.steps.front()) {
    if (!take_missions_up_to(step->mission_version)) {
      ring_.steps.pop_front();
      continue;
    }
    entry_->tick_index = step->tick_index;
    entry_->inputs.now_ns = step->now_ns;
    entry_->inputs.sensor = step->sensor;
    entry_->inputs.neighbours = step->neighbours;
    entry_->outputs = step->outputs;
    ring_.steps.pop_front();
    bool ok = true;
    if (last_tick_ != 0 && entry_->tick_index != last_tick_ + 1) {
      stats_.ticks_lost += entry_->tick_index - last_tick_ - 1;
      ok = writer.write_gap(entry_->tick_index - last_tick_ - 1);
    }
    ok = ok && writer.write_tick(*entry_);
    if (!ok && stats_.first_error.empty()) stats_.first_error = "cannot write the tick record " + record_path_;
    last_tick_ = entry_->tick_index;
    ++stats_.ticks_recorded;
    wrote = true;
  }
  if (wrote) std::fflush(record_);  // a killed process loses at most one drain period
}

void DurableWriter::run() {
  // Normal scheduling whatever the thread that created this one had (the comms run at SCHED_FIFO).
  const sched_param normal{0};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  VesselCheckpoint checkpoint;
  while (running_.load()) {
    wake_.wait_for_ns(kDrainPeriodNs);
    drain();
    if (checkpoint_.read(checkpoint) && !checkpoint_path_.empty()) {
      std::string error;
      if (write_checkpoint(checkpoint_path_, checkpoint, error)) {
        ++stats_.checkpoints_written;
      } else {
        ++stats_.checkpoint_failures;
        if (stats_.first_error.empty()) stats_.first_error = "checkpoint not written: " + error;
      }
    }
  }
  drain();
}

void DurableWriter::stop() {
  if (thread_.joinable()) {
    running_ = false;
    wake_.post();
    thread_.join();
  }
  if (record_ != nullptr) {
    std::fclose(record_);
    record_ = nullptr;
  }
  delete sink_;
  sink_ = nullptr;
}

}  // namespace flotilla
