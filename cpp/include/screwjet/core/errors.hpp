// SPDX-License-Identifier: BSD-3-Clause
// Helpers that throw std::invalid_argument with "expected ..., got ..." messages.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace screwjet::internal {

template <typename... Parts>
std::string concat(Parts&&... parts) {
  std::ostringstream os;
  (os << ... << std::forward<Parts>(parts));
  return os.str();
}

/// Throws std::invalid_argument built from the streamed parts.
template <typename... Parts>
[[noreturn]] void fail(Parts&&... parts) {
  throw std::invalid_argument(concat(std::forward<Parts>(parts)...));
}

}  // namespace screwjet::internal
