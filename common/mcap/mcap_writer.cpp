#include "common/mcap/mcap_writer.hpp"

#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "common/results/atomic_file.hpp"

namespace flotilla::mcap {
namespace {

constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : unsigned char {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// One record: opcode, uint64 content length, content (little-endian integers, strings and byte
// arrays with a uint32 length prefix).
class Record {
 public:
  explicit Record(Opcode op) : bytes_(9, 0) { bytes_[0] = op; }
  Record& u8(std::uint8_t v) { return le(v, 1); }
  Record& u16(std::uint16_t v) { return le(v, 2); }
  Record& u32(std::uint32_t v) { return le(v, 4); }
  Record& u64(std::uint64_t v) { return le(v, 8); }
  Record& str(const std::string& s) { return u32(static_cast<std::uint32_t>(s.size())).raw(s.data(), s.size()); }
  Record& raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    bytes_.insert(bytes_.end(), p, p + n);
    return *this;
  }
  std::size_t size() const { return bytes_.size(); }
  // The record, with its length filled in.
  std::vector<unsigned char> done() {
    const std::uint64_t length = bytes_.size() - 9;
    for (int k = 0; k < 8; ++k) bytes_[1 + static_cast<std::size_t>(k)] = static_cast<unsigned char>(length >> (8 * k));
    return std::move(bytes_);
  }

 private:
  Record& le(std::uint64_t v, int n) {
    for (int k = 0; k < n; ++k) bytes_.push_back(static_cast<unsigned char>(v >> (8 * k)));
    return *this;
  }
  std::vector<unsigned char> bytes_;
};

Record& string_map(Record& r, const Metadata& m) {
  std::size_t n = 0;
  for (const auto& [k, v] : m) n += 8 + k.size() + v.size();
  r.u32(static_cast<std::uint32_t>(n));
  for (const auto& [k, v] : m) r.str(k).str(v);
  return r;
}

}  // namespace

Writer::~Writer() {
  if (file_ != nullptr) {
    std::string ignored;
    close(ignored);
  }
}

bool Writer::open(const std::string& path, const WriterOptions& options, std::string& error) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  path_ = path;
  options_ = options;
  put(std::vector<unsigned char>(kMagic, kMagic + 8));
  put(Record(kHeader).str(options_.profile).str(options_.library).done());
  if (failed_) error = error_;
  return !failed_;
}

void Writer::put(const std::vector<unsigned char>& bytes, bool data_section) {
  if (failed_ || file_ == nullptr) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    failed_ = true;
    error_ = "cannot write " + path_ + ": " + std::strerror(errno);
    return;
  }
  if (data_section) data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  schema_records_.push_back(Record(kSchema).u16(id).str(name).str(encoding).str(data).done());
  put(schema_records_.back());
  return id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding, const Metadata& metadata) {
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  Record r(kChannel);
  r.u16(id).u16(schema_id).str(topic).str(message_encoding);
  channel_records_.push_back(string_map(r, metadata).done());
  put(channel_records_.back());
  channel_counts_[id] = 0;
  return id;
}

bool Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                   std::uint64_t publish_time_ns, const unsigned char* data, std::size_t size) {
  if (file_ == nullptr || failed_) return false;
  const std::uint64_t log_time = message_count_ == 0 ? log_time_ns : std::max(log_time_ns, last_time_);
  if (!chunk_.empty() && log_time - chunk_start_ >= options_.chunk_duration_ns && !flush_chunk()) return false;
  if (message_count_ == 0) first_time_ = log_time;
  last_time_ = log_time;
  if (chunk_.empty()) chunk_start_ = log_time;
  chunk_end_ = log_time;
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  std::vector<unsigned char> rec =
      Record(kMessage).u16(channel_id).u32(sequence).u64(log_time).u64(publish_time_ns).raw(data, size).done();
  chunk_.insert(chunk_.end(), rec.begin(), rec.end());
  ++channel_counts_[channel_id];
  ++message_count_;
  if (chunk_.size() >= options_.chunk_bytes) return flush_chunk();
  return true;
}

// The open chunk (compressed), then one Message Index per channel in it.
bool Writer::flush_chunk() {
  if (chunk_.empty()) return !failed_;
  ChunkIndexEntry entry;
  entry.start_time = chunk_start_;
  entry.end_time = chunk_end_;
  entry.uncompressed_size = chunk_.size();
  std::vector<unsigned char> body;
  std::string compression;
  if (options_.compression == Compression::kZstd) {
    body.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(body.data(), body.size(), chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) {
      failed_ = true;
      error_ = std::string("zstd compression failed: ") + ZSTD_getErrorName(n);
      return false;
    }
    body.resize(n);
    compression = "zstd";
  } else {
    body = chunk_;
  }
  entry.compressed_size = body.size();
  entry.chunk_offset = offset_;
  const std::uint32_t crc = crc32(chunk_.data(), chunk_.size());
  put(Record(kChunk).u64(chunk_start_).u64(chunk_end_).u64(chunk_.size()).u32(crc).str(compression)
          .u64(body.size()).raw(body.data(), body.size()).done());
  entry.chunk_length = offset_ - entry.chunk_offset;
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, rows] : chunk_index_) {
    entry.message_index_offsets.emplace_back(channel, offset_);
    Record r(kMessageIndex);
    r.u16(channel).u32(static_cast<std::uint32_t>(rows.size() * 16));
    for (const auto& [time, at] : rows) r.u64(time).u64(at);
    put(r.done());
  }
  entry.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(entry));
  chunk_.clear();
  chunk_index_.clear();
  if (!failed_ && std::fflush(file_) != 0) {
    failed_ = true;
    error_ = "cannot write " + path_ + ": " + std::strerror(errno);
  }
  return !failed_;
}

void Writer::write_summary_and_footer() {
  put(Record(kDataEnd).u32(data_crc_).done(), false);
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  std::vector<std::vector<unsigned char>> offsets;  // Summary Offset records, one per group
  const auto group = [&](Opcode op, const std::vector<std::vector<unsigned char>>& records) {
    if (records.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : records) {
      put(r, false);
      summary_crc = crc32(r.data(), r.size(), summary_crc);
    }
    offsets.push_back(Record(kSummaryOffset).u8(op).u64(start).u64(offset_ - start).done());
  };
  group(kSchema, schema_records_);
  group(kChannel, channel_records_);
  Record stats(kStatistics);
  stats.u64(message_count_).u16(static_cast<std::uint16_t>(schema_records_.size()))
      .u32(static_cast<std::uint32_t>(channel_records_.size())).u32(0).u32(0)
      .u32(static_cast<std::uint32_t>(chunk_indexes_.size())).u64(first_time_).u64(last_time_)
      .u32(static_cast<std::uint32_t>(channel_counts_.size() * 10));
  for (const auto& [channel, n] : channel_counts_) stats.u16(channel).u64(n);
  group(kStatistics, {stats.done()});
  std::vector<std::vector<unsigned char>> indexes;
  for (const ChunkIndexEntry& c : chunk_indexes_) {
    Record r(kChunkIndex);
    r.u64(c.start_time).u64(c.end_time).u64(c.chunk_offset).u64(c.chunk_length)
        .u32(static_cast<std::uint32_t>(c.message_index_offsets.size() * 10));
    for (const auto& [channel, at] : c.message_index_offsets) r.u16(channel).u64(at);
    r.u64(c.message_index_length).str(options_.compression == Compression::kZstd ? "zstd" : "")
        .u64(c.compressed_size).u64(c.uncompressed_size);
    indexes.push_back(r.done());
  }
  group(kChunkIndex, indexes);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& r : offsets) {
    put(r, false);
    summary_crc = crc32(r.data(), r.size(), summary_crc);
  }
  // The footer: its CRC covers the summary up to and including summary_offset_start.
  std::vector<unsigned char> footer = Record(kFooter).u64(summary_start).u64(summary_offset_start).done();
  footer[1] = 20;  // content length: the two offsets and the CRC
  summary_crc = crc32(footer.data(), footer.size(), summary_crc);
  for (int k = 0; k < 4; ++k) footer.push_back(static_cast<unsigned char>(summary_crc >> (8 * k)));
  put(footer, false);
  put(std::vector<unsigned char>(kMagic, kMagic + 8), false);
}

bool Writer::close(std::string& error) {
  if (file_ == nullptr) return true;
  flush_chunk();
  write_summary_and_footer();
  if (std::fclose(file_) != 0 && !failed_) {
    failed_ = true;
    error_ = "cannot close " + path_ + ": " + std::strerror(errno);
  }
  file_ = nullptr;
  if (failed_) error = error_;
  return !failed_;
}

std::uint64_t Writer::messages(std::uint16_t channel_id) const {
  const auto it = channel_counts_.find(channel_id);
  return it == channel_counts_.end() ? 0 : it->second;
}

}  // namespace flotilla::mcap
