// SPDX-License-Identifier: BSD-3-Clause
// MechanismDataTpl: the preallocated workspace of the closure constraints of a mechanism.
#pragma once

#include <cstddef>
#include <vector>

#include "screwjet/core/types.hpp"
#include "screwjet/model/data.hpp"
#include "screwjet/model/mechanism.hpp"

namespace screwjet {

/// \brief Workspace of one mechanism for the closure constraints (algorithm/
/// mechanism_closure.hpp): one joint-screw workspace per loop chain, and the stacked
/// constraint Jacobian and residual. One MechanismData per thread.
template <typename Scalar_>
struct MechanismDataTpl {
  using Scalar = Scalar_;
  std::vector<DataTpl<Scalar>> loops;   ///< the order-0 spatial workspace of each loop chain
  std::vector<VectorX<Scalar>> loop_q;  ///< each loop's joint values, in traversal order
  Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>
      jacobian;              ///< (6 L, n): rows 6l..6l+5 are loop l's constraint
  VectorX<Scalar> residual;  ///< (6 L): loop l's log(f_l(q)) in rows 6l..6l+5

  /// \note allocates; the only place the closure constraints do.
  explicit MechanismDataTpl(const MechanismTpl<Scalar>& mech)
      : jacobian(Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>::Zero(6 * mech.loopCount(),
                                                                             mech.dof())),
        residual(VectorX<Scalar>::Zero(6 * mech.loopCount())) {
    for (const auto& l : mech.loops()) {
      loops.emplace_back(l.loop.chain(), 0, Frame::Spatial, -1);
      loop_q.push_back(VectorX<Scalar>::Zero(l.loop.dof()));
    }
  }
  int loopCount() const { return int(loops.size()); }
};

using MechanismData = MechanismDataTpl<double>;

}  // namespace screwjet
