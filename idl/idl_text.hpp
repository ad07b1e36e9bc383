// The text of idl/flotilla.idl, built in (idl/CMakeLists.txt): the OMG IDL schema of every type,
// for files that carry their own schema (the gateway's MCAP recording).
#pragma once

namespace flotilla::msg {
extern const char* const kIdlText;
}  // namespace flotilla::msg
