// The Cortex-M7 port's start-up (startup.cpp): what the replay needs from it.
#pragma once

#include <cstdint>

namespace flotilla::port {

// The main stack's deepest use so far, in bytes below its top, from the pattern painted at reset
// over the lowest kStackPaintBytes below the reset handler's frame (a measurement, not a bound).
std::uint32_t stack_high_water_bytes() noexcept;
inline constexpr std::uint32_t kStackPaintBytes = 256u * 1024u;
// The main stack's top (initial SP), from the linker script.
std::uint32_t stack_top_address() noexcept;

}  // namespace flotilla::port
