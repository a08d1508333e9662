// SPDX-License-Identifier: BSD-3-Clause
// A tree target's path: the serial chain of its support, and the maps between the path's joint
// numbers and the tree's (MATH.md §9). Every derivative of a tree target is the chain kernel
// run on this chain (compute* of screw_derivatives.hpp, dense.hpp), placed in tree numbers.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "screwjet/algorithm/dense.hpp"
#include "screwjet/algorithm/screw_derivatives.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/tree.hpp"
#include "screwjet/model/tree_targets.hpp"

namespace screwjet {

/// \brief Renames the entries of a path's index table (rows (i, b_1..b_v) in path joint
/// numbers, derivativeIndex()) into tree joint numbers, joints[k] for path joint k. The rows
/// keep the path's canonical order; the multi-indices stay sorted because joints (a support)
/// is increasing. \note no heap allocation.
inline void renameDerivativeIndex(DerivativeIndex& index, const std::vector<int>& joints) {
  for (Eigen::Index c = 0; c < index.rows(); ++c) {
    for (Eigen::Index k = 0; k < index.cols(); ++k) index(c, k) = joints[std::size_t(index(c, k))];
  }
}

/// \brief Writes the dense tree tensor D of shape (6, n, ..., n) (v trailing n-axes, C order)
/// of a path's compact order-v block (all of the path's joints active): entry (i; b) of the
/// block goes to D[:, joints[i], every permutation of joints[b]], everything else is zero.
/// \param[out] out  denseScalarCount(n, v) scalars. \note no heap allocation.
template <typename Derived, typename S>
void writeTreeDense(const Eigen::MatrixBase<Derived>& block,
                    Frame frame,
                    const std::vector<int>& joints,
                    int n,
                    int v,
                    S* out) {
  const std::size_t total = denseScalarCount(n, v);
  constexpr std::size_t kClearBlock = std::size_t(1) << 20;  // cleared in blocks, polled
  for (std::size_t at = 0; at < total; at += kClearBlock) {
    if (at > 0) internal::pollCancel();
    std::fill(out + at, out + std::min(total, at + kClearBlock), S(0));
  }
  std::array<std::size_t, kMaxOrder + 2> stride{};  // [0]: component, [1]: i, [2..]: b
  stride[std::size_t(v) + 1] = 1;
  for (int k = v; k >= 0; --k) stride[std::size_t(k)] = stride[std::size_t(k) + 1] * std::size_t(n);
  internal::forEachEntry(frame, int(joints.size()), v, [&](int i, const int* b, std::int64_t c) {
    if ((c & 0xFFFF) == 0xFFFF) internal::pollCancel();
    std::array<int, kMaxOrder> perm{};
    for (int k = 0; k < v; ++k) perm[std::size_t(k)] = joints[std::size_t(b[k])];
    const auto col = block.col(c);
    do {
      std::size_t offset = std::size_t(joints[std::size_t(i)]) * stride[1];
      for (int k = 0; k < v; ++k)
        offset += std::size_t(perm[std::size_t(k)]) * stride[std::size_t(k) + 2];
      for (int comp = 0; comp < 6; ++comp) out[std::size_t(comp) * stride[0] + offset] = col(comp);
    } while (std::next_permutation(perm.begin(), perm.begin() + v));
  });
}

/// \brief The serial chain from `base` to `tip` along the tree: the joints of tip's support
/// that come after base's body (all of them for a base on the ground), the first offset taken
/// from the base frame, the tip frame as the chain's tip. Its joint k is tree joint
/// joints[k] (returned through `joints` when given).
/// \throws std::invalid_argument when base's body is not on tip's path, or no joint lies
/// between them.
template <typename S>
ChainTpl<S> pathBetween(const TreeTpl<S>& tree,
                        const TreeTargetTpl<S>& base,
                        const TreeTargetTpl<S>& tip,
                        std::vector<int>* joints = nullptr) {
  if (tip.body < 0) internal::fail("tip: the frame is fixed on the ground; no joint moves it");
  const std::vector<int>& support = tree.support(tip.body);
  std::size_t first = 0;
  if (base.body >= 0) {
    const auto at = std::find(support.begin(), support.end(), base.body);
    if (at == support.end()) {
      internal::fail("base: body ", base.body, " is not on the path of the tip (body ", tip.body,
                     ")");
    }
    first = std::size_t(at - support.begin()) + 1;
  }
  if (first >= support.size()) {
    internal::fail("base: no joint lies between the base (body ", base.body, ") and the tip (body ",
                   tip.body, ")");
  }
  const int m = int(support.size() - first);
  Matrix6X<S> screws(6, m);
  std::vector<Matrix4<S>> offsets(static_cast<std::size_t>(m));
  std::vector<JointType> kinds(static_cast<std::size_t>(m));
  for (int k = 0; k < m; ++k) {
    const int r = support[first + std::size_t(k)];
    screws.col(k) = tree.bodyScrews().col(r);
    kinds[std::size_t(k)] = tree.jointType(r);
    offsets[std::size_t(k)] = tree.relativePlacement(r).homogeneous();
  }
  // The first joint's offset is from its parent body; the chain's base is the base frame.
  offsets[0] = (base.placement.inverse() * tree.relativePlacement(support[first])).homogeneous();
  if (joints != nullptr) joints->assign(support.begin() + std::ptrdiff_t(first), support.end());
  return ChainTpl<S>::fromBody(screws, offsets, tip.placement.homogeneous(), kinds);
}

/// \brief The path of a target on a body: `chain` = tree.path(body, placement), whose joint k
/// is tree joint joints[k] = support(body)[k] (increasing), with the target as its tip.
template <typename Scalar>
struct TreePathTpl {
  ChainTpl<Scalar> chain;
  std::vector<int> joints;
  int tree_dof = 0;

  /// \throws std::invalid_argument for a target on the ground (no joint moves it: it has no
  /// path) or a body out of range.
  static TreePathTpl of(const TreeTpl<Scalar>& tree, const TreeTargetTpl<Scalar>& target) {
    if (target.body < 0) {
      internal::fail(
          "body: the target is fixed on the ground; no joint moves it, so it has no "
          "path chain");
    }
    return TreePathTpl{tree.path(target.body, target.placement), tree.support(target.body),
                       tree.dof()};
  }

  /// Path joint values q_path[k] = q_tree[joints[k]]. \note no heap allocation when q_path
  /// already has joints.size() entries.
  template <typename DerivedTree, typename DerivedPath>
  void gather(const Eigen::MatrixBase<DerivedTree>& q_tree,
              Eigen::MatrixBase<DerivedPath>& q_path) const {
    if (q_tree.size() != tree_dof) {
      internal::fail("q: expected ", tree_dof, " joint values, got ", q_tree.size());
    }
    for (std::size_t k = 0; k < joints.size(); ++k) q_path(Eigen::Index(k)) = q_tree(joints[k]);
  }

  /// The (6, n) tree Jacobian of the path's (6, m) one: column joints[k] is path column k, the
  /// columns of joints off the path are zero. \note no heap allocation when J_tree is (6, n).
  template <typename DerivedPath>
  void scatterColumns(const Eigen::MatrixBase<DerivedPath>& J_path,
                      Matrix6X<Scalar>& J_tree) const {
    J_tree.setZero(6, tree_dof);
    for (std::size_t k = 0; k < joints.size(); ++k)
      J_tree.col(joints[k]) = J_path.col(Eigen::Index(k));
  }

  /// The index table of the path's compact order-v block in tree joint numbers
  /// (renameDerivativeIndex). \note allocates.
  DerivativeIndex derivativeIndex(Frame frame, int v) const {
    DerivativeIndex index = screwjet::derivativeIndex(frame, int(joints.size()), v);
    renameDerivativeIndex(index, joints);
    return index;
  }

  /// The dense tree tensor of the path's compact order-v block (writeTreeDense).
  /// \note no heap allocation.
  template <typename Derived>
  void writeDense(const Eigen::MatrixBase<Derived>& block, Frame frame, int v, Scalar* out) const {
    writeTreeDense(block, frame, joints, tree_dof, v, out);
  }
};

using TreePath = TreePathTpl<double>;

}  // namespace screwjet
