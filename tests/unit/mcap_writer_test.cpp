// common/mcap: the file's frame, read back here by offsets the spec gives (the whole file is
// read by Foxglove's own reader in tests/system/mcap_test.py): magic at both ends, the footer's
// offsets and CRC, the Data End's CRC, a chunk per chunk_bytes or per second of log time, counts
// per channel, and a
// path that cannot be created refused with the reason.
#include <gtest/gtest.h>
#include <zstd.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/mcap/mcap_writer.hpp"
#include "common/results/atomic_file.hpp"

namespace {

using flotilla::crc32;
using flotilla::mcap::Compression;
using flotilla::mcap::Writer;
using flotilla::mcap::WriterOptions;

std::vector<unsigned char> read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::uint64_t u64_at(const std::vector<unsigned char>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int k = 7; k >= 0; --k) v = (v << 8) | b[at + static_cast<std::size_t>(k)];
  return v;
}

// Opcodes of the records from `at` to `end`, in order.
std::vector<int> opcodes(const std::vector<unsigned char>& b, std::size_t at, std::size_t end) {
  std::vector<int> ops;
  while (at < end) {
    ops.push_back(b[at]);
    at += 9 + u64_at(b, at + 1);
  }
  return ops;
}

std::string write_file(Compression compression, std::size_t chunk_bytes, int messages, std::uint64_t step_ns = 1) {
  const std::string path = ::testing::TempDir() + "/mcap_writer_test.mcap";
  Writer w;
  std::string error;
  WriterOptions options;
  options.compression = compression;
  options.chunk_bytes = chunk_bytes;
  EXPECT_TRUE(w.open(path, options, error)) << error;
  const std::uint16_t schema = w.add_schema("t::A", "omgidl", "module t { struct A { long x; }; };");
  const std::uint16_t a = w.add_channel(schema, "a", "cdr", {{"partition", "p"}});
  const std::uint16_t b = w.add_channel(schema, "b", "cdr", {});
  const unsigned char payload[8] = {0, 1, 0, 0, 7, 0, 0, 0};
  for (int k = 0; k < messages; ++k) {
    EXPECT_TRUE(w.write(k % 3 == 0 ? b : a, static_cast<std::uint32_t>(k), 1000u + step_ns * static_cast<std::uint64_t>(k), 999,
                        payload, sizeof payload));
  }
  EXPECT_EQ(w.messages(a) + w.messages(b), static_cast<std::uint64_t>(messages));
  EXPECT_EQ(w.messages(b), static_cast<std::uint64_t>((messages + 2) / 3));
  EXPECT_TRUE(w.close(error)) << error;
  return path;
}

void expect_frame(const std::vector<unsigned char>& f, std::size_t chunks) {
  const unsigned char magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  ASSERT_GT(f.size(), 16u + 29u);
  EXPECT_TRUE(std::equal(magic, magic + 8, f.begin()));
  EXPECT_TRUE(std::equal(magic, magic + 8, f.end() - 8));
  const std::size_t footer = f.size() - 8 - 29;
  ASSERT_EQ(f[footer], 0x02);
  EXPECT_EQ(u64_at(f, footer + 1), 20u);
  const std::uint64_t summary_start = u64_at(f, footer + 9);
  const std::uint64_t summary_offsets = u64_at(f, footer + 17);
  const std::uint32_t summary_crc = crc32(f.data() + summary_start, footer + 25 - summary_start);
  EXPECT_EQ(summary_crc, static_cast<std::uint32_t>(u64_at(f, footer + 25) & 0xFFFFFFFFu));
  // Data End just before the summary, with the CRC of everything before it.
  const std::size_t data_end = summary_start - 13;
  ASSERT_EQ(f[data_end], 0x0F);
  EXPECT_EQ(crc32(f.data(), data_end), static_cast<std::uint32_t>(u64_at(f, data_end + 9) & 0xFFFFFFFFu));
  const std::vector<int> data = opcodes(f, 8, data_end);
  EXPECT_EQ(data.front(), 0x01);  // Header
  EXPECT_EQ(std::count(data.begin(), data.end(), 0x06), static_cast<long>(chunks));
  const std::vector<int> summary = opcodes(f, summary_start, summary_offsets);
  EXPECT_EQ(std::count(summary.begin(), summary.end(), 0x08), static_cast<long>(chunks));  // a Chunk Index each
  EXPECT_EQ(std::count(summary.begin(), summary.end(), 0x0B), 1);                           // Statistics
  EXPECT_EQ(opcodes(f, summary_offsets, footer), std::vector<int>(4, 0x0E));  // schemas, channels, stats, indexes
}

TEST(McapWriter, OneChunkPerChunkBytesAndAValidFrame) {
  // 30 messages of 8 + 31 bytes each: a chunk closes once it passes 200 bytes, every 6th message.
  expect_frame(read_all(write_file(Compression::kNone, 200, 30)), 5);
  expect_frame(read_all(write_file(Compression::kZstd, 200, 31)), 6);
  expect_frame(read_all(write_file(Compression::kZstd, 1u << 20, 1000)), 1);
  // Messages 0.4 s apart: a chunk spans at most 1 s of log time, so 3 messages each (and 1 last).
  expect_frame(read_all(write_file(Compression::kZstd, 1u << 20, 10, 400'000'000)), 4);
}

TEST(McapWriter, AZstdChunkHoldsItsRecordsUncompressed) {
  const std::vector<unsigned char> f = read_all(write_file(Compression::kZstd, 1u << 20, 100));
  std::size_t at = 8;
  while (f[at] != 0x06) at += 9 + u64_at(f, at + 1);
  const std::uint64_t uncompressed = u64_at(f, at + 25);
  const std::uint32_t crc = static_cast<std::uint32_t>(u64_at(f, at + 33) & 0xFFFFFFFFu);
  ASSERT_EQ(std::string(f.begin() + static_cast<long>(at) + 41, f.begin() + static_cast<long>(at) + 45), "zstd");
  const std::uint64_t compressed = u64_at(f, at + 45);
  std::vector<unsigned char> records(uncompressed);
  ASSERT_EQ(ZSTD_decompress(records.data(), records.size(), f.data() + at + 53, compressed), uncompressed);
  EXPECT_EQ(crc32(records.data(), records.size()), crc);
  EXPECT_EQ(opcodes(records, 0, records.size()), std::vector<int>(100, 0x05));
}

TEST(McapWriter, APathThatCannotBeCreatedIsRefusedWithTheReason) {
  Writer w;
  std::string error;
  EXPECT_FALSE(w.open("/nonexistent-folder/x.mcap", WriterOptions{}, error));
  EXPECT_NE(error.find("/nonexistent-folder/x.mcap"), std::string::npos) << error;
  EXPECT_FALSE(w.write(1, 0, 0, 0, nullptr, 0));
}

}  // namespace
