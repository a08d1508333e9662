// SPDX-License-Identifier: BSD-3-Clause
// Runtime order -> compile-time order: one instantiation per order 1..kMaxOrder.
#pragma once

#include <type_traits>
#include <utility>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"

namespace screwjet::internal {

template <typename F, int... Orders>
decltype(auto) withOrderImpl(int order, F&& f, std::integer_sequence<int, Orders...>) {
  using R = decltype(f(std::integral_constant<int, 1>{}));
  if constexpr (std::is_void_v<R>) {
    ((order == Orders + 1 ? (f(std::integral_constant<int, Orders + 1>{}), true) : false) || ...);
  } else {
    R result{};
    ((order == Orders + 1 ? (result = f(std::integral_constant<int, Orders + 1>{}), true)
                          : false) ||
     ...);
    return result;
  }
}

/// \brief Calls f(std::integral_constant<int, order>{}) for order in 1..MaxOrder.
/// \throws std::invalid_argument when order is outside 1..MaxOrder.
template <int MaxOrder = kMaxOrder, typename F>
decltype(auto) withOrder(int order, F&& f) {
  if (order < 1 || order > MaxOrder) {
    fail("order must be an integer in 1..", MaxOrder, " (SCREWJET_MAX_ORDER); got ", order);
  }
  return withOrderImpl(order, std::forward<F>(f), std::make_integer_sequence<int, MaxOrder>{});
}

}  // namespace screwjet::internal
