// Arm semihosting (bkpt 0xAB, the M-profile trap) for the Cortex-M7 port: files, console and
// exit through the debugger or QEMU (-semihosting-config enable=on,target=native). Each call
// stops the core while the host does the work, so it is for the replay harness only, never
// inside a control step. No heap, no newlib stdio.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware/executive/tick_record.hpp"

namespace flotilla::port {

namespace semihosting {

enum Op : std::uint32_t {
  kOpen = 0x01,
  kClose = 0x02,
  kWrite0 = 0x04,
  kWrite = 0x05,
  kRead = 0x06,
  kFlen = 0x0C,
  kGetCmdline = 0x15,
  kExit = 0x18,
  kExitExtended = 0x20,
};

// SYS_OPEN modes (ISO C fopen modes in the order the specification lists them).
enum Mode : std::uint32_t { kReadBinary = 1, kWriteBinary = 5 };

std::int32_t call(std::uint32_t op, const void* argument) noexcept;

// A file handle, or -1.
std::int32_t open(const char* path, Mode mode) noexcept;
bool close(std::int32_t handle) noexcept;
// True when every byte was written.
bool write(std::int32_t handle, const void* data, std::size_t size) noexcept;
// The number of bytes read (less than size at the end of the file), or -1.
std::int32_t read(std::int32_t handle, void* data, std::size_t size) noexcept;
std::int32_t file_length(std::int32_t handle) noexcept;
// The command line QEMU passes (-semihosting-config ...,arg=A,arg=B: "A B"); false if none.
bool command_line(char* buffer, std::size_t capacity) noexcept;
void write0(const char* text) noexcept;
[[noreturn]] void exit(int code) noexcept;

}  // namespace semihosting

// Console output without printf: text and integers formatted here.
void print(const char* text) noexcept;
void print_u64(std::uint64_t value) noexcept;
void print_i64(std::int64_t value) noexcept;
void print_hex64(std::uint64_t value) noexcept;

// A record file read through semihosting, buffered (a semihosting call per 4 KiB, not per field).
class SemihostingSource final : public record::ByteSource {
 public:
  explicit SemihostingSource(std::int32_t handle) noexcept : handle_(handle) {}
  bool read(void* data, std::size_t size) noexcept override;

 private:
  bool refill() noexcept;
  std::int32_t handle_;
  std::uint8_t buffer_[4096]{};
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
};

// A record file written through semihosting, buffered; flush() before closing.
class SemihostingSink final : public record::ByteSink {
 public:
  explicit SemihostingSink(std::int32_t handle) noexcept : handle_(handle) {}
  bool write(const void* data, std::size_t size) noexcept override;
  bool flush() noexcept;
  bool failed() const noexcept { return failed_; }

 private:
  std::int32_t handle_;
  std::uint8_t buffer_[4096]{};
  std::size_t used_ = 0;
  bool failed_ = false;
};

}  // namespace flotilla::port
