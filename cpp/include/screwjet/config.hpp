// SPDX-License-Identifier: BSD-3-Clause
// Compile-time configuration: the highest derivative order and internal assertions.
#pragma once

#include <cassert>

/// Highest derivative order instantiated by the order dispatcher (MATH.md §4).
/// May be raised per translation unit; a Data built with one value must be used with it.
#ifndef SCREWJET_MAX_ORDER
#define SCREWJET_MAX_ORDER 8
#endif

static_assert(SCREWJET_MAX_ORDER >= 1 && SCREWJET_MAX_ORDER <= 16,
              "SCREWJET_MAX_ORDER must lie in 1..16");

/// Internal invariant check, compiled out under NDEBUG. Argument errors throw instead.
#define SCREWJET_ASSERT(cond) assert(cond)

namespace screwjet {
/// Highest derivative order available at run time.
inline constexpr int kMaxOrder = SCREWJET_MAX_ORDER;
}  // namespace screwjet
