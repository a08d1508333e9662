// SPDX-License-Identifier: BSD-3-Clause
// Expansion of a compact derivative block into the dense symmetric tensor (6, n, n, ..., n).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "screwjet/core/errors.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/model/data.hpp"

namespace screwjet {

/// \brief Number of scalars of the dense order-v tensor of n joints, 6 n^(v+1), saturating at
/// SIZE_MAX (so a size check never overflows).
inline std::size_t denseScalarCount(int n, int v) {
  long double count = 6;
  for (int k = 0; k <= v; ++k) count *= n;
  const long double cap = (long double)std::numeric_limits<std::size_t>::max();
  return count >= cap ? std::numeric_limits<std::size_t>::max() : std::size_t(count);
}

/// \brief Writes the dense tensor D of shape (6, n, n, ..., n) (v trailing n-axes, C order)
/// with D[k, i, a_1..a_v] = component k of d^v X_i / dq_a1..dq_av, from a compact order-v
/// block of `active` joints in `frame`: every permutation of each sorted multi-index receives
/// the entry, everything outside the pattern is zero.
/// \param[out] out  6 n^(v+1) scalars.
/// \note no heap allocation.
template <typename Derived, typename S>
void writeDense(const Eigen::MatrixBase<Derived>& block, Frame frame, int active, int n, int v,
                S* out) {
  const std::size_t total = denseScalarCount(n, v);
  std::fill(out, out + total, S(0));
  std::array<std::size_t, kMaxOrder + 2> stride{};  // stride[0]: component, [1]: i, [2..]: a
  stride[std::size_t(v) + 1] = 1;
  for (int k = v; k >= 0; --k) stride[std::size_t(k)] = stride[std::size_t(k) + 1] * std::size_t(n);
  internal::forEachEntry(frame, active, v, [&](int i, const int* b, std::int64_t c) {
    std::array<int, kMaxOrder> perm{};
    std::copy(b, b + v, perm.begin());
    const auto col = block.col(c);
    do {
      std::size_t offset = std::size_t(i) * stride[1];
      for (int k = 0; k < v; ++k) offset += std::size_t(perm[std::size_t(k)]) * stride[std::size_t(k) + 2];
      for (int comp = 0; comp < 6; ++comp) out[std::size_t(comp) * stride[0] + offset] = col(comp);
    } while (std::next_permutation(perm.begin(), perm.begin() + v));
  });
}

/// \brief Where each column of a compact order-v block lands in the dense tensor: for column
/// c, the offsets offsets[start[c]], ..., offsets[start[c + 1] - 1] within one component's
/// slice of n^(v+1) scalars (one offset per distinct permutation of its multi-index). Built
/// once per (frame, active, n, v), it turns the dense export into a zero fill and a flat
/// scatter, instead of re-enumerating multisets and permutations on every call.
struct DenseLayout {
  Frame frame = Frame::Spatial;
  int active = 0, n = 0, v = 0;
  std::size_t slice = 0;               ///< n^(v+1), scalars per component
  std::vector<std::int64_t> start;     ///< m + 1 entries
  std::vector<std::uint32_t> offsets;  ///< every nonzero position of one component
  bool dense = false;                  ///< every position is an entry (no zero fill needed)

  /// Bytes the table of (frame, active, n, v) needs, without building it (saturating).
  static long double estimateBytes(Frame frame, int active, int n, int v) {
    const long double positions = (long double)denseScalarCount(n, v) / 6;  // an upper bound
    return (long double)(internal::entryCount(active, v, frame) + 1) * sizeof(std::int64_t) +
           positions * sizeof(std::uint32_t);
  }

  /// \throws std::invalid_argument if one slice has 2^32 scalars or more (use writeDense).
  /// \note allocates.
  DenseLayout(Frame frame_, int active_, int n_, int v_)
      : frame(frame_), active(active_), n(n_), v(v_), slice(denseScalarCount(n_, v_) / 6) {
    if (v < 1 || v > kMaxOrder || active < 1 || active > n) {
      internal::fail("DenseLayout: expected 1 <= order <= ", kMaxOrder, " and 1 <= active <= n, got order ", v,
                     ", active ", active, ", n ", n);
    }
    if (slice > std::numeric_limits<std::uint32_t>::max()) {
      internal::fail("DenseLayout: one component of the dense tensor has ", slice,
                     " scalars, beyond 32-bit offsets");
    }
    std::array<std::size_t, kMaxOrder + 1> stride{};  // stride[0]: i, [1..]: a
    stride[std::size_t(v)] = 1;
    for (int k = v - 1; k >= 0; --k) stride[std::size_t(k)] = stride[std::size_t(k) + 1] * std::size_t(n);
    start.reserve(std::size_t(internal::entryCount(active, v, frame)) + 1);
    start.push_back(0);
    internal::forEachEntry(frame, active, v, [&](int i, const int* b, std::int64_t) {
      std::array<int, kMaxOrder> perm{};
      std::copy(b, b + v, perm.begin());
      do {
        std::size_t offset = std::size_t(i) * stride[0];
        for (int k = 0; k < v; ++k) offset += std::size_t(perm[std::size_t(k)]) * stride[std::size_t(k) + 1];
        offsets.push_back(std::uint32_t(offset));
      } while (std::next_permutation(perm.begin(), perm.begin() + v));
      start.push_back(std::int64_t(offsets.size()));
    });
    dense = offsets.size() == slice;
  }

  /// Writes the dense tensor (6 x slice scalars at out) of a compact block of this layout
  /// (a row-major 6 x m block: Block6 or a map of one). \note no heap allocation.
  template <typename Derived, typename S>
  void write(const Eigen::DenseBase<Derived>& block, S* out) const {
    static_assert(bool(Derived::IsRowMajor), "DenseLayout::write expects a row-major 6 x m block");
    const std::int64_t m = std::int64_t(start.size()) - 1;
    SCREWJET_ASSERT(block.cols() == m && block.outerStride() == m);
    const std::int64_t* first = start.data();
    const std::uint32_t* at = offsets.data();
    const bool one_each = std::int64_t(offsets.size()) == m;  // order 1: one position per entry
    for (int comp = 0; comp < 6; ++comp) {
      const S* src = block.derived().data() + comp * m;
      S* dst = out + std::size_t(comp) * slice;
      if (!dense) std::fill(dst, dst + slice, S(0));
      if (one_each) {
        for (std::int64_t c = 0; c < m; ++c) dst[at[c]] = src[c];
        continue;
      }
      for (std::int64_t c = 0; c < m; ++c) {
        const S value = src[c];
        for (std::int64_t p = first[c], end = first[c + 1]; p < end; ++p) dst[at[p]] = value;
      }
    }
  }
};

/// \brief Dense order-`order` tensor of data (after computeScrewDerivatives), checked against
/// a byte limit first. \throws std::invalid_argument if it would exceed memory_limit.
/// \note allocates the returned vector.
template <typename S>
std::vector<S> denseScrewDerivative(const DataTpl<S>& data,
                                    int order,
                                    std::size_t memory_limit = kDefaultMemoryLimit) {
  if (order < 1 || order > data.max_order) {
    internal::fail("order must be in 1..", data.max_order, " for this Data; got ", order);
  }
  const std::size_t count = denseScalarCount(data.num_joints, order);
  const long double bytes = (long double)count * sizeof(S);
  if (bytes > (long double)memory_limit) {
    internal::fail("the dense order-", order, " tensor for ", data.num_joints, " joints needs ",
                   bytes, " bytes, over the limit of ", memory_limit,
                   " bytes; use the compact values/index form or raise the limit");
  }
  std::vector<S> out(count);
  writeDense(data.derivatives[std::size_t(order)], data.frame, data.active_joints,
             data.num_joints, order, out.data());
  return out;
}

}  // namespace screwjet
