// SPDX-License-Identifier: BSD-3-Clause
// ChainTpl: an immutable serial chain holding both descriptions of MATH.md §2.
#pragma once

#include <optional>
#include <vector>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/joint.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/joint_set.hpp"

namespace screwjet {

/// \brief A 4 x 4 matrix as a rigid pose: checked (finite, last row (0, 0, 0, 1), R
/// orthonormal with det +1, within tol) and R projected onto SO(3).
/// \throws std::invalid_argument naming `name` and what is wrong.
template <typename S>
SE3Tpl<S> rigidPose(const Matrix4<S>& m,
                    const char* name = "T",
                    S tol = Tolerances<S>{}.unit_norm) {
  return internal::validatePose<S>(m, name, -1, tol);
}

/// \brief An immutable serial chain of n one-DOF joints (MATH.md §2).
///
/// Joint r (0-based here) connects body r-1 (ground for r = 0) to body r. Both descriptions
/// are stored and kept consistent:
///  - body-fixed: C_r = C_{r-1} B_r exp(X_r q_r) (screws X_r in body r's frame, offsets B_r);
///  - spatial (POE): C_r = exp(Y_0 q_0) ... exp(Y_r q_r) A_r, with A_r = B_0 ... B_r and
///    Y_r = Ad(A_r) X_r.
/// The tip (tool) frame is fixed on the last body: C_tip = C_{n-1} T, and home = A_{n-1} T.
/// Immutable after construction, so one chain may be shared by any number of threads. The
/// joints' set-up and accessors are the tree's (internal::JointSetTpl, parents r - 1).
template <typename Scalar_>
class ChainTpl : public internal::JointSetTpl<Scalar_> {
  using Base = internal::JointSetTpl<Scalar_>;

 public:
  using Scalar = Scalar_;
  using SE3 = SE3Tpl<Scalar>;
  using Pose = Matrix4<Scalar>;

  /// \brief Chain from the spatial (product of exponentials) description.
  /// \param[in] screws      Y_r, 6 x n, the joint screws in the spatial frame at q = 0.
  /// \param[in] home        the tip pose at q = 0 (4 x 4).
  /// \param[in] body_poses  optional A_r, the pose of each body at q = 0; by default every
  ///                        body frame coincides with the home frame at q = 0.
  /// \param[in] kinds       optional joint kinds, checked against the screws (else inferred).
  /// \throws std::invalid_argument for a non-unit axis, a zero screw, a non-rigid pose, or
  ///         sizes that do not match.
  static ChainTpl fromSpatial(const Matrix6X<Scalar>& screws,
                              const Pose& home,
                              const std::vector<Pose>& body_poses = {},
                              const std::vector<JointType>& kinds = {},
                              const Tolerances<Scalar>& tol = {}) {
    const int n = checkCount(screws, kinds);
    if (!body_poses.empty() && int(body_poses.size()) != n) {
      internal::fail("body_poses: expected ", n, " poses (one per joint), got ", body_poses.size());
    }
    ChainTpl c;
    c.Y_ = c.validateScrews(screws, kinds, tol);
    const SE3 home_pose = internal::validatePose<Scalar>(home, "home", -1, tol.unit_norm);
    const std::vector<int> parents = serialParents(n);
    c.placeFromPoses(parents, body_poses, home_pose, tol);
    c.tip_ = c.A_.back().inverse() * home_pose;
    c.home_ = home_pose;
    c.initJointFrames(parents);
    return c;
  }

  /// \brief Chain from the body-fixed description.
  /// \param[in] screws   X_r, 6 x n, joint screws in body r's own frame.
  /// \param[in] offsets  B_r, the pose of body r relative to body r-1 at q_r = 0 (n poses).
  /// \param[in] tip      the tip frame relative to the last body (identity by default).
  static ChainTpl fromBody(const Matrix6X<Scalar>& screws,
                           const std::vector<Pose>& offsets,
                           const std::optional<Pose>& tip = std::nullopt,
                           const std::vector<JointType>& kinds = {},
                           const Tolerances<Scalar>& tol = {}) {
    const int n = checkCount(screws, kinds);
    if (int(offsets.size()) != n) {
      internal::fail("offsets: expected ", n, " poses (one per joint), got ", offsets.size());
    }
    ChainTpl c;
    c.X_ = c.validateScrews(screws, kinds, tol);
    const std::vector<int> parents = serialParents(n);
    c.placeFromOffsets(parents, offsets, tol);
    c.tip_ = tip ? internal::validatePose<Scalar>(*tip, "tip", -1, tol.unit_norm) : SE3();
    c.home_ = c.A_.back() * c.tip_;
    c.initJointFrames(parents);
    return c;
  }

  /// Tip frame relative to the last body.
  const SE3& tip() const { return tip_; }
  /// Tip pose at q = 0.
  const SE3& home() const { return home_; }
  /// The joint whose body carries body r: r - 1 (-1, the ground, for r = 0). A chain is the
  /// tree whose every parent is the previous joint (model/tree.hpp), and the forward
  /// kinematics kernel reads the topology through this one function.
  int parent(int r) const { return r - 1; }

  /// G_{n-1}^-1 T: the tip relative to the last joint frame (jointFrame(n - 1)).
  const SE3& tipFromJointFrame() const { return tip_j_; }

 private:
  ChainTpl() = default;

  static int checkCount(const Matrix6X<Scalar>& screws, const std::vector<JointType>& kinds) {
    const int n = int(screws.cols());
    if (n < 1) internal::fail("a chain needs at least one joint; got screws of shape (6, 0)");
    if (!kinds.empty() && int(kinds.size()) != n) {
      internal::fail("kinds: expected ", n, " joint kinds, got ", kinds.size());
    }
    return n;
  }

  static std::vector<int> serialParents(int n) {
    std::vector<int> parents(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) parents[std::size_t(r)] = r - 1;
    return parents;
  }

  // The joint frames (shared with the tree), then the tip in the last one.
  void initJointFrames(const std::vector<int>& parents) {
    Base::initJointFrames(parents);
    tip_j_ = G_.back().inverse() * tip_;
  }

  using Base::A_;
  using Base::B_;
  using Base::G_;
  using Base::X_;
  using Base::Y_;
  SE3 tip_, home_, tip_j_;
};

using Chain = ChainTpl<double>;

}  // namespace screwjet
