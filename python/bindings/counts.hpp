// SPDX-License-Identifier: BSD-3-Clause
// Entry counts that do not saturate: the exact count as a Python int (entry_count) and a
// long double estimate for size checks and their messages (compactEntryCount stops at
// INT64_MAX, which is right for refusing sizes but wrong as a reported number).
#pragma once

#include <pybind11/pybind11.h>

#include "screwjet/screwjet.hpp"

namespace screwjet::python {

namespace py = pybind11;

/// Highest order entry_count takes (far beyond MAX_ORDER; bounds the exact computation).
constexpr int kMaxEntryCountOrder = 10000;

/// C(n + v - 1, v + 1) (spatial, body) or n C(n + v - 1, v) (hybrid), n for v = 0, exactly.
py::int_ exactEntryCount(long long n, int order, Frame frame);

/// The same count as a long double (relative error ~1e-18; no overflow below 1e4932).
long double approximateEntryCount(long long n, int order, Frame frame);

}  // namespace screwjet::python
