#include "common/rt/allocation_counter.hpp"

#include <cerrno>
#include <cstdlib>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* ptr, std::size_t size);
void __libc_free(void* ptr);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace flotilla::rt {
namespace {
// Initial-exec TLS: reading it never allocates (a dynamic TLS block could).
thread_local bool t_armed __attribute__((tls_model("initial-exec"))) = false;
thread_local std::uint64_t t_allocations __attribute__((tls_model("initial-exec"))) = 0;
thread_local std::uint64_t t_frees __attribute__((tls_model("initial-exec"))) = 0;

inline void count_allocation() noexcept {
  if (t_armed) ++t_allocations;
}
inline void count_free(const void* ptr) noexcept {
  if (t_armed && ptr != nullptr) ++t_frees;
}
}  // namespace

void arm_allocation_counting() noexcept { t_armed = true; }
void disarm_allocation_counting() noexcept { t_armed = false; }
AllocationCounts thread_allocation_counts() noexcept { return AllocationCounts{t_allocations, t_frees}; }
void reset_thread_allocation_counts() noexcept {
  t_allocations = 0;
  t_frees = 0;
}

}  // namespace flotilla::rt

using flotilla::rt::count_allocation;
using flotilla::rt::count_free;

#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer (FLOTILLA_SANITIZE) the allocator is ASan's: replacing malloc and operator
// new with glibc's would hide every heap access from it and free ASan's blocks (strdup, the
// interceptors) with glibc's free. ASan's own allocation hooks count the same calls instead
// (a realloc that moves counts as one allocation and one free).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void on_sanitizer_malloc(const volatile void*, std::size_t) { count_allocation(); }
void on_sanitizer_free(const volatile void* ptr) { count_free(const_cast<const void*>(ptr)); }
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_sanitizer_malloc, on_sanitizer_free);
}  // namespace
#else
extern "C" {
void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  count_allocation();
  return __libc_realloc(ptr, size);
}
void free(void* ptr) {
  count_free(ptr);
  __libc_free(ptr);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_allocation();
  void* ptr = __libc_memalign(alignment, size);
  if (ptr == nullptr) return ENOMEM;
  *out = ptr;
  return 0;
}
}

namespace {
void* new_impl(std::size_t size) {
  count_allocation();
  void* ptr = __libc_malloc(size == 0 ? 1 : size);
  if (ptr == nullptr) throw std::bad_alloc();
  return ptr;
}
void* new_aligned_impl(std::size_t size, std::align_val_t alignment) {
  count_allocation();
  void* ptr = __libc_memalign(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
  if (ptr == nullptr) throw std::bad_alloc();
  return ptr;
}
void delete_impl(void* ptr) noexcept {
  count_free(ptr);
  __libc_free(ptr);
}
}  // namespace

void* operator new(std::size_t size) { return new_impl(size); }
void* operator new[](std::size_t size) { return new_impl(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t alignment) { return new_aligned_impl(size, alignment); }
void* operator new[](std::size_t size, std::align_val_t alignment) { return new_aligned_impl(size, alignment); }
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_memalign(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_memalign(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
}
void operator delete(void* ptr) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr) noexcept { delete_impl(ptr); }
void operator delete(void* ptr, std::size_t) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr, std::size_t) noexcept { delete_impl(ptr); }
void operator delete(void* ptr, const std::nothrow_t&) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr, const std::nothrow_t&) noexcept { delete_impl(ptr); }
void operator delete(void* ptr, std::align_val_t) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr, std::align_val_t) noexcept { delete_impl(ptr); }
void operator delete(void* ptr, std::size_t, std::align_val_t) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr, std::size_t, std::align_val_t) noexcept { delete_impl(ptr); }
void operator delete(void* ptr, std::align_val_t, const std::nothrow_t&) noexcept { delete_impl(ptr); }
void operator delete[](void* ptr, std::align_val_t, const std::nothrow_t&) noexcept { delete_impl(ptr); }
#endif  // __SANITIZE_ADDRESS__
