#include "file_stream.hpp"

namespace flotilla::port_tools {

OutputsStream::OutputsStream(const char* path) : file_(std::fopen(path, "rb")) {
  if (file_ == nullptr) return;
  source_ = FileSource(file_);
  ok_ = reader_.begin(kind_, config_) == record::ReadStatus::kOk;
}

OutputsStream::~OutputsStream() {
  if (file_ != nullptr) std::fclose(file_);
}

record::ReadStatus OutputsStream::next(std::uint64_t& tick_index, record::TickOutputs& outputs) {
  if (kind_ == record::StreamKind::kOutputs) return reader_.next_outputs(tick_index, outputs);
  const record::ReadStatus status = reader_.next_tick(entry_);
  if (status == record::ReadStatus::kOk) {
    tick_index = entry_.tick_index;
    outputs = entry_.outputs;
  }
  return status;
}

}  // namespace flotilla::port_tools
