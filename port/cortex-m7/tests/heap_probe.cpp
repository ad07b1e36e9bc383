// A deliberate violation of the port's no-heap rule: it calls malloc and free, and brings its own
// _sbrk so that the link itself succeeds; check_no_heap.py must then reject the ELF
// (test port_no_heap_check_rejects_malloc). Never built by default.
#include <cstddef>
#include <cstdlib>

#include "port/cortex-m7/semihosting.hpp"

extern "C" void* _sbrk(std::ptrdiff_t increment) {
  alignas(8) static unsigned char pool[4096];
  static std::size_t used = 0;
  void* at = &pool[used];
  used += static_cast<std::size_t>(increment);
  return at;
}

int main() {
  void* volatile p = std::malloc(64);
  flotilla::port::print(p != nullptr ? "allocated\n" : "no memory\n");
  std::free(p);
  return 0;
}
