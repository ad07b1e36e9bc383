// Checkpoint files of fixed size: written atomically (a temporary file, then rename, so a kill at
// any moment leaves the previous file or the new one, never a torn one), read back whole, fields
// packed into and out of their bytes, and a CRC-32 to check them with. POSIX only; no logging:
// errors are returned.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace flotilla {

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32). `previous`: the CRC of the bytes before these,
// to run it over data in pieces (crc32(b, nb, crc32(a, na)) is the CRC of a then b).
std::uint32_t crc32(const unsigned char* data, std::size_t n, std::uint32_t previous = 0);

enum class FileSync {
  kNone,     // survives the writer's death (the page cache keeps the data), not a power cut
  kDurable,  // fsync of the file before the rename and of its folder after
};

// False with the reason in `error` (the previous file, if any, is left as it was).
bool write_file_atomically(const std::string& path, const unsigned char* data, std::size_t n, FileSync sync,
                           std::string& error);

// One field at byte offset `at` of a file's buffer, in this machine's byte order (the files are
// read back where they were written); `at` moves past it.
template <typename T>
void put_field(unsigned char* buffer, std::size_t& at, const T& value) {
  std::memcpy(buffer + at, &value, sizeof(T));
  at += sizeof(T);
}
template <typename T>
T get_field(const unsigned char* buffer, std::size_t& at) {
  T value;
  std::memcpy(&value, buffer + at, sizeof(T));
  at += sizeof(T);
  return value;
}

enum class FileRead { kOk, kMissing, kWrongSize, kError };

// Reads a file that must be exactly n bytes into data. kWrongSize and kError set `why`.
FileRead read_exact_file(const std::string& path, unsigned char* data, std::size_t n, std::string& why);

}  // namespace flotilla
