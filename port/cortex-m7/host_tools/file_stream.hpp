// The tick record's ByteSink and ByteSource over a FILE* (host tools only).
#pragma once

#include <cstdio>

#include "firmware/executive/tick_record.hpp"

namespace flotilla::port_tools {

class FileSink final : public record::ByteSink {
 public:
  explicit FileSink(std::FILE* file) noexcept : file_(file) {}
  bool write(const void* data, std::size_t size) noexcept override {
    return std::fwrite(data, 1, size, file_) == size;
  }

 private:
  std::FILE* file_;
};

class FileSource final : public record::ByteSource {
 public:
  explicit FileSource(std::FILE* file) noexcept : file_(file) {}
  bool read(void* data, std::size_t size) noexcept override { return std::fread(data, 1, size, file_) == size; }

 private:
  std::FILE* file_;
};

// A record stream of either kind, read as (tick_index, outputs) pairs.
class OutputsStream {
 public:
  explicit OutputsStream(const char* path);
  ~OutputsStream();
  OutputsStream(const OutputsStream&) = delete;
  OutputsStream& operator=(const OutputsStream&) = delete;
  bool ok() const { return ok_; }
  record::StreamKind kind() const { return kind_; }
  const ExecutiveConfig& config() const { return config_; }
  // kOk and the next tick's outputs, or the stream's end status.
  record::ReadStatus next(std::uint64_t& tick_index, record::TickOutputs& outputs);

 private:
  std::FILE* file_ = nullptr;
  FileSource source_{nullptr};
  record::RecordReader reader_{source_};
  record::StreamKind kind_ = record::StreamKind::kTicks;
  ExecutiveConfig config_;
  record::TickEntry entry_;
  bool ok_ = false;
};

}  // namespace flotilla::port_tools
