#include "port/cortex-m7/semihosting.hpp"

#include <cstring>

namespace flotilla::port {

namespace semihosting {

namespace {
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
}  // namespace

std::int32_t call(std::uint32_t op, const void* argument) noexcept {
  register std::uint32_t r0 asm("r0") = op;
  register const void* r1 asm("r1") = argument;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}

std::int32_t open(const char* path, Mode mode) noexcept {
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(path), mode, std::strlen(path)};
  return call(kOpen, block);
}

bool close(std::int32_t handle) noexcept {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(kClose, block) == 0;
}

bool write(std::int32_t handle, const void* data, std::size_t size) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(data), size};
  return call(kWrite, block) == 0;  // the number of bytes NOT written
}

std::int32_t read(std::int32_t handle, void* data, std::size_t size) noexcept {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle), reinterpret_cast<std::uint32_t>(data), size};
  const std::int32_t not_read = call(kRead, block);
  if (not_read < 0 || static_cast<std::size_t>(not_read) > size) return -1;
  return static_cast<std::int32_t>(size - static_cast<std::size_t>(not_read));
}

std::int32_t file_length(std::int32_t handle) noexcept {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  return call(kFlen, block);
}

bool command_line(char* buffer, std::size_t capacity) noexcept {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buffer), capacity};
  if (capacity == 0 || call(kGetCmdline, block) != 0) return false;
  buffer[capacity - 1] = '\0';
  return true;
}

void write0(const char* text) noexcept { call(kWrite0, text); }

void exit(int code) noexcept {
  // SYS_EXIT_EXTENDED carries the exit status (QEMU: the process's exit code); SYS_EXIT, its
  // fallback, only success or failure.
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(code)};
  call(kExitExtended, block);
  call(kExit, reinterpret_cast<const void*>(code == 0 ? kAdpStoppedApplicationExit : 0x20023u));
  for (;;) {
  }
}

}  // namespace semihosting

void print(const char* text) noexcept { semihosting::write0(text); }

void print_u64(std::uint64_t value) noexcept {
  char digits[21];
  std::size_t at = sizeof(digits) - 1;
  digits[at] = '\0';
  do {
    digits[--at] = static_cast<char>('0' + value % 10u);
    value /= 10u;
  } while (value != 0);
  semihosting::write0(&digits[at]);
}

void print_i64(std::int64_t value) noexcept {
  if (value < 0) {
    semihosting::write0("-");
    print_u64(static_cast<std::uint64_t>(-(value + 1)) + 1u);
  } else {
    print_u64(static_cast<std::uint64_t>(value));
  }
}

void print_hex64(std::uint64_t value) noexcept {
  char text[19] = "0x";
  for (int k = 0; k < 16; ++k) text[2 + k] = "0123456789abcdef"[(value >> (60 - 4 * k)) & 0xFu];
  text[18] = '\0';
  semihosting::write0(text);
}

bool SemihostingSource::refill() noexcept {
  const std::int32_t got = semihosting::read(handle_, buffer_, sizeof(buffer_));
  begin_ = 0;
  end_ = got > 0 ? static_cast<std::size_t>(got) : 0;
  if (got <= 0) eof_ = true;
  return end_ > 0;
}

bool SemihostingSource::read(void* data, std::size_t size) noexcept {
  auto* out = static_cast<std::uint8_t*>(data);
  while (size > 0) {
    if (begin_ == end_ && (eof_ || !refill())) return false;
    const std::size_t n = size < end_ - begin_ ? size : end_ - begin_;
    std::memcpy(out, &buffer_[begin_], n);
    begin_ += n;
    out += n;
    size -= n;
  }
  return true;
}

bool SemihostingSink::write(const void* data, std::size_t size) noexcept {
  const auto* in = static_cast<const std::uint8_t*>(data);
  while (size > 0 && !failed_) {
    if (used_ == sizeof(buffer_) && !flush()) return false;
    const std::size_t n = size < sizeof(buffer_) - used_ ? size : sizeof(buffer_) - used_;
    std::memcpy(&buffer_[used_], in, n);
    used_ += n;
    in += n;
    size -= n;
  }
  return !failed_;
}

bool SemihostingSink::flush() noexcept {
  if (used_ > 0 && !semihosting::write(handle_, buffer_, used_)) failed_ = true;
  used_ = 0;
  return !failed_;
}

}  // namespace flotilla::port
