// SPDX-License-Identifier: BSD-3-Clause
// Singularities of a mechanism for a given set of input joints (MATH.md §9): configuration-
// space (constraint), forward (type II) and inverse (type I), from the ranks of the blocks of
// the constraint Jacobian, with the higher-order test of a locked mechanism's mobility.
#pragma once

#include <Eigen/SVD>
#include <algorithm>
#include <string>
#include <vector>

#include "screwjet/algorithm/closure_derivatives.hpp"
#include "screwjet/algorithm/mechanism_mobility.hpp"
#include "screwjet/algorithm/mechanism_tools.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/mechanism.hpp"

namespace screwjet {

/// What a mechanism's singularity analysis found at a configuration.
template <typename Scalar_>
struct MechanismSingularitiesTpl {
  using Scalar = Scalar_;
  int rank = 0;          ///< rank of the stacked constraint Jacobian J (6 L x n)
  int passive_rank = 0;  ///< rank of J_P, the passive joints' columns
  int passive_count = 0;
  /// Configuration space: the mechanism's own motion (no joint locked) is not a smooth
  /// manifold of dimension n - rank J here (a bifurcation, a shaky or cone point).
  bool configuration_space = false;
  /// Forward (type II): rank J_P < passive_count, the locked inputs do not hold the
  /// mechanism at first order.
  bool forward = false;
  /// Inverse (type I): a motion of the mechanism moves inputs but not the output body.
  bool inverse = false;
  /// The mechanism's local mobility, and with the inputs locked (its dof > 0: the locked
  /// mechanism really moves; 0 with forward: shaky, rigid at higher order).
  LocalMobilityTpl<Scalar> mobility, locked_mobility;
  std::vector<std::string> findings;  ///< one sentence per finding
};

using MechanismSingularities = MechanismSingularitiesTpl<double>;

/// \brief The singularities of `mech` at q for the input joints `inputs` and the output body
/// `output` (MATH.md §9). The local mobility analyses run to `order` (both the free
/// mechanism and the one with its inputs locked).
/// \throws std::invalid_argument for wrong arguments or a q that does not close a loop.
/// \note allocates.
template <typename S, typename Derived>
MechanismSingularitiesTpl<S> classifySingularities(const MechanismTpl<S>& mech,
                                                   const Eigen::MatrixBase<Derived>& q_in,
                                                   const std::vector<int>& inputs,
                                                   int output,
                                                   int order = 3,
                                                   S tol = S(1e-8),
                                                   S closure_tol = S(1e-9)) {
  using Dense = internal::DenseMatrix<S>;
  using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  const int n = mech.dof();
  std::vector<bool> locked(std::size_t(n), false);
  for (std::size_t k = 0; k < inputs.size(); ++k) {
    const int j = inputs[k];
    if (j < 0 || j >= n)
      internal::fail("inputs[", k, "]: expected a joint in 0..", n - 1, ", got ", j);
    if (locked[std::size_t(j)]) internal::fail("inputs[", k, "]: joint ", j, " is named twice");
    locked[std::size_t(j)] = true;
  }
  if (output < 0 || output >= mech.bodyCount()) {
    internal::fail("output: expected a body number in 0..", mech.bodyCount() - 1, ", got ", output);
  }
  MechanismSingularitiesTpl<S> out;
  out.mobility = localMobility(mech, q_in, order, tol, closure_tol);  // checks q and closure
  out.locked_mobility = localMobility(mech, q_in, order, tol, closure_tol, locked);
  // J and the output's twist map Jo (6 x n: the signed screws of the tree path at q).
  const internal::ClosureSystem<S> sys(mech, Vec(q_in), 0, output, closure_tol);
  const Dense& J = sys.J;
  const Dense& Jo = sys.Jo;
  std::vector<int> passive;
  for (int j = 0; j < n; ++j) {
    if (!locked[std::size_t(j)]) passive.push_back(j);
  }
  Dense JP(J.rows(), Eigen::Index(passive.size()));
  for (std::size_t k = 0; k < passive.size(); ++k) JP.col(Eigen::Index(k)) = J.col(passive[k]);
  out.rank = internal::svdSplit<S>(J, tol).rank;
  out.passive_rank = internal::svdSplit<S>(JP, tol).rank;
  out.passive_count = int(passive.size());
  // Inverse: a kernel motion with the output still and an input moving.
  const Dense& K = out.mobility.kernel;
  if (K.cols() > 0 && !inputs.empty()) {
    // The output rates of the kernel's motions, Jo K (K orthonormal): its kernel, with the
    // singular values measured against the size of Jo (a relative rank would count the
    // rounding noise of a zero block as full rank).
    const Dense JoK = Jo * K;
    const Eigen::JacobiSVD<Dense> svd(JoK, Eigen::ComputeFullV);
    const S size = std::max(S(1), Jo.norm());
    Eigen::Index r = 0;
    while (r < svd.singularValues().size() && svd.singularValues()(r) > tol * size) ++r;
    const Dense still = svd.matrixV().rightCols(K.cols() - r);  // d x m
    // No still motion, no inverse singularity (and no rows to take of an empty matrix).
    if (still.cols() > 0) {
      Dense moved(Eigen::Index(inputs.size()), still.cols());
      for (std::size_t k = 0; k < inputs.size(); ++k) {
        moved.row(Eigen::Index(k)) = K.row(inputs[k]) * still;
      }
      out.inverse = moved.cwiseAbs().maxCoeff() > tol;
    }
  }
  out.forward = out.passive_rank < out.passive_count;
  out.configuration_space = out.mobility.kind != MobilityKind::Regular;
  if (out.configuration_space) {
    out.findings.push_back(internal::concat(
        "configuration-space singularity: the motion is ", mobilityKindName(out.mobility.kind),
        " here (first-order DOF ", out.mobility.first_order_dof, ", DOF ", out.mobility.dof, ")"));
  }
  if (out.forward) {
    const bool mobile = out.locked_mobility.dof > 0;
    out.findings.push_back(
        internal::concat("forward (type II) singularity: with the inputs locked, first-order DOF ",
                         out.locked_mobility.first_order_dof, "; ",
                         mobile ? "the locked mechanism is mobile (DOF "
                                : "at higher order it is rigid or shaky (DOF ",
                         out.locked_mobility.dof, " to order ", order, ")"));
  }
  if (out.inverse) {
    out.findings.push_back(
        "inverse (type I) singularity: the inputs can move with the output at rest");
  }
  if (out.findings.empty()) out.findings.push_back("no singularity for these inputs");
  return out;
}

}  // namespace screwjet
