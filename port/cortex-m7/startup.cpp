// Reset and fault handling for the Cortex-M7 port on QEMU's mps2-an500 (mps2_an500.ld): the
// vector table, the reset handler (FPU on before any FP instruction, .data copied from its load
// address, .bss zeroed, the stack painted, static constructors, main, semihosting exit), and
// handlers that report a fault and exit. No heap, no newlib start-up code (-nostartfiles).
#include <cstddef>
#include <cstdint>

#include "port/cortex-m7/semihosting.hpp"
#include "port/cortex-m7/startup.hpp"

extern "C" {
// From the linker script.
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end, __stack_top;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

// main, under another name: ISO C++ does not let a program call main itself.
int flotilla_application_main() asm("main");
void Reset_Handler();
void flotilla_start() noexcept;
void Default_Handler();
void HardFault_Handler();
}

namespace {

constexpr std::uint32_t kStackPattern = 0xA5C3F00Du;
std::uint32_t* g_paint_bottom = nullptr;

void paint_stack() noexcept {
  std::uint32_t* sp = nullptr;
  asm volatile("mov %0, sp" : "=r"(sp));
  auto* bottom = reinterpret_cast<std::uint32_t*>(reinterpret_cast<std::uintptr_t>(&__stack_top) - flotilla::port::kStackPaintBytes);
  for (std::uint32_t* p = bottom; p < sp - 16; ++p) *p = kStackPattern;
  g_paint_bottom = bottom;
}

[[noreturn]] void fault(const char* what) noexcept {
  flotilla::port::print("\nFAULT: ");
  flotilla::port::print(what);
  flotilla::port::print("\n");
  flotilla::port::semihosting::exit(3);
}

}  // namespace

namespace flotilla::port {

std::uint32_t stack_top_address() noexcept { return reinterpret_cast<std::uintptr_t>(&__stack_top); }

std::uint32_t stack_high_water_bytes() noexcept {
  const std::uint32_t* p = g_paint_bottom;
  if (p == nullptr) return 0;
  while (p < &__stack_top && *p == kStackPattern) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace flotilla::port

extern "C" {

// Naked: no compiler-generated code (which may touch FP registers) before CP10/CP11 are enabled.
__attribute__((naked, noreturn)) void Reset_Handler() {
  asm volatile(
      "ldr r0, =0xE000ED88      \n"  // CPACR
      "ldr r1, [r0]             \n"
      "orr r1, r1, #(0xF << 20) \n"  // CP10, CP11: full access
      "str r1, [r0]             \n"
      "dsb                      \n"
      "isb                      \n"
      "b flotilla_start         \n");
}

void flotilla_start() noexcept {
  for (std::uint32_t *src = &__data_load, *dst = &__data_start; dst < &__data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = &__bss_start; dst < &__bss_end;) *dst++ = 0;
  paint_stack();
  for (auto* ctor = __init_array_start; ctor < __init_array_end; ++ctor) (*ctor)();
  flotilla::port::semihosting::exit(flotilla_application_main());
}

void Default_Handler() { fault("unexpected exception"); }
void HardFault_Handler() { fault("hard fault"); }
void MemManage_Handler() { fault("memory management fault"); }
void BusFault_Handler() { fault("bus fault"); }
void UsageFault_Handler() { fault("usage fault"); }

// Eigen's and the standard library's assertions (with NDEBUG there are none; kept so that newlib's
// __assert_func, which prints through stdio and so allocates, can never be linked).
[[noreturn]] void __assert_func(const char*, int, const char*, const char* expression) {
  fault(expression);
}
[[noreturn]] void abort() { fault("abort"); }

using Handler = void (*)();
__attribute__((section(".isr_vector"), used)) const Handler g_vector_table[16] = {
    reinterpret_cast<Handler>(&__stack_top),
    Reset_Handler,
    Default_Handler,     // NMI
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,     // SVCall
    Default_Handler,     // DebugMonitor
    nullptr,
    Default_Handler,     // PendSV
    Default_Handler,     // SysTick (its interrupt is never enabled: the replay only reads its counter)
};

}  // extern "C"
