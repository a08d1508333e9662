// SPDX-License-Identifier: BSD-3-Clause
// The one check of a derivative order, and the public entry counts of the compact blocks.
//
// Why one function: the order arrives at every entry point (C++ workspaces, compute*
// functions, the Python bindings); a single check gives one wording everywhere, "order:
// expected an int in 1..8 (screwjet.MAX_ORDER), got 9", and one place to change it.
#pragma once

#include <cstdint>
#include <string>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/types.hpp"

namespace screwjet {

/// \brief "an int in lo..hi", with " (screwjet.MAX_ORDER)" when hi is kMaxOrder: the expected
/// part of every order message (the bindings use it for a wrong type too).
inline std::string orderRangeText(int lo, int hi) {
  return internal::concat("an int in ", lo, "..", hi,
                          hi == kMaxOrder ? " (screwjet.MAX_ORDER)" : "");
}

/// \brief Checks a derivative order: lo <= order <= hi.
/// \throws std::invalid_argument "<name>: expected an int in lo..hi (screwjet.MAX_ORDER), got
/// <order>" otherwise.
inline void checkOrder(long long order,
                       int lo = 1,
                       int hi = kMaxOrder,
                       const char* name = "order") {
  if (order < lo || order > hi)
    internal::fail(name, ": expected ", orderRangeText(lo, hi), ", got ", order);
}

/// \brief Number of columns of a compact order-v block of the joint screws of n (active)
/// joints in `frame` (order 0: the n screws): C(n + v - 1, v + 1) for spatial and body,
/// n C(n + v - 1, v) for hybrid. Saturates at INT64_MAX (far beyond any memory limit).
inline std::int64_t compactEntryCount(int n, int order, Frame frame) {
  return internal::entryCount(n, order, frame);
}

/// \brief Number of sorted multisets of size v over n joints, C(n + v - 1, v): the columns of
/// a compact block of pose derivatives (FkData) or mass-matrix derivatives. Saturates.
inline std::int64_t multisetEntryCount(int n, int order) {
  return internal::multisetCount(n, order);
}

}  // namespace screwjet
