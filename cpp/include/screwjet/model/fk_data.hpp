// SPDX-License-Identifier: BSD-3-Clause
// FkDataTpl: the preallocated workspace of the fk derivatives (algorithm/fk_derivatives.hpp).
#pragma once

#include <cstddef>
#include <vector>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/multiset.hpp"
#include "screwjet/core/order.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/data.hpp"

namespace screwjet {

/// A derivative of f as its top 3 x 4 block [dR | dp] (the last row of a derivative is 0).
template <typename S>
using PoseBlocks = Eigen::Matrix<S, 12, Eigen::Dynamic>;

/// \brief Workspace of the fk derivatives up to max_order: blocks[v] holds one 3 x 4 block per
/// sorted multiset b of size v over the active joints (colex order), stored column-major in
/// a 12-vector: d^v f / dq_b1..dq_bv = hat(S_b1) ... hat(S_bv) f (MATH.md §5).
template <typename Scalar_>
struct FkDataTpl {
  using Scalar = Scalar_;
  DataTpl<Scalar> kinematics;
  int max_order;
  std::vector<PoseBlocks<Scalar>> blocks;

  /// \note allocates; refuses (std::invalid_argument) a workspace over memory_limit. Polls the
  /// thread's CancelScope while it clears the blocks.
  FkDataTpl(const ChainTpl<Scalar>& chain,
            int max_order_,
            int body = -1,
            std::size_t memory_limit = kDefaultMemoryLimit)
      : kinematics(chain, 0, Frame::Spatial, body), max_order(max_order_) {
    checkOrder(max_order);
    const int na = kinematics.active_joints;
    long double bytes = 0;
    for (int v = 1; v <= max_order; ++v)
      bytes += (long double)internal::multisetCount(na, v) * 12 * sizeof(Scalar);
    if (bytes > (long double)memory_limit) {
      internal::fail("the order-", max_order, " fk derivatives of ", na, " joints need ", bytes,
                     " bytes, over the memory limit of ", memory_limit, " bytes");
    }
    kinematics.binomials = internal::BinomialTable(na + max_order + 1, max_order + 1);
    blocks.resize(std::size_t(max_order) + 1);
    for (int v = 1; v <= max_order; ++v)
      internal::setZeroPolled(blocks[std::size_t(v)], 12, internal::multisetCount(na, v));
  }
};

using FkData = FkDataTpl<double>;

}  // namespace screwjet
