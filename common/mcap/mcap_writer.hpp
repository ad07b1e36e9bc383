// An MCAP file writer (https://mcap.dev/spec, major version 0), written from the specification:
// the container Foxglove and ROS 2 bags use. Pure: the standard library and libzstd.
//
// The file: magic, Header, the Schema and Channel records as they are added, then the messages in
// Chunks (zstd-compressed, or uncompressed), each followed by its Message Index records; Data End
// with the data section's CRC; the Summary (every Schema, Channel, one Statistics, every Chunk
// Index), the Summary Offsets of its groups, the Footer with the summary's CRC, magic. So both an
// indexed reader (from the summary) and a streaming one (from the start) read every message.
//
// A writer that dies leaves every closed chunk readable from the start (no summary).
// Not thread-safe: one thread writes. Messages of one channel should come in log-time order
// (log_time is clamped to the previous message's, so the Message Indexes stay sorted).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace flotilla::mcap {

enum class Compression { kNone, kZstd };

struct WriterOptions {
  std::string profile;              // "" (none), or e.g. "ros2"
  std::string library = "flotilla";
  Compression compression = Compression::kZstd;
  std::size_t chunk_bytes = 1u << 20;  // a chunk is closed once its records pass this size,
  std::uint64_t chunk_duration_ns = 1'000'000'000;  // or span this much log time; then flushed to the file,
                                                    // so a writer killed loses at most the open chunk
  int zstd_level = 3;
};

using Metadata = std::vector<std::pair<std::string, std::string>>;

class Writer {
 public:
  Writer() = default;
  ~Writer();  // closes the file if still open (without the summary's error report)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Creates (truncates) `path` and writes the magic and Header. False with the reason in `error`.
  bool open(const std::string& path, const WriterOptions& options, std::string& error);

  // Ids from 1, in the order added; to be added before the messages that use them.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const Metadata& metadata);

  // One message; times in nanoseconds (log_time: when recorded; publish_time: when sent).
  bool write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, const unsigned char* data, std::size_t size);

  // Writes the last chunk, the summary and the footer, and closes. False (with `error`) if any
  // write failed since open.
  bool close(std::string& error);

  std::uint64_t messages(std::uint16_t channel_id) const;

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time = 0, end_time = 0, chunk_offset = 0, chunk_length = 0;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> message_index_offsets;
    std::uint64_t message_index_length = 0, compressed_size = 0, uncompressed_size = 0;
  };

  void put(const std::vector<unsigned char>& bytes, bool data_section = true);
  bool flush_chunk();
  void write_summary_and_footer();

  std::FILE* file_ = nullptr;
  std::string path_;
  WriterOptions options_;
  bool failed_ = false;
  std::string error_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::vector<unsigned char>> schema_records_, channel_records_;  // repeated in the summary
  std::vector<unsigned char> chunk_;  // the open chunk's records, uncompressed
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;  // per channel
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
};

}  // namespace flotilla::mcap
