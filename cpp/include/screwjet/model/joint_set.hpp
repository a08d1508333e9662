// SPDX-License-Identifier: BSD-3-Clause
// JointSetTpl: what a serial chain and a tree share, their joints in both descriptions of
// MATH.md §2 and their joint frames, set up once for any table of parents (a chain's are r - 1),
// and the check of a rigid pose they use.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/joint.hpp"
#include "screwjet/core/rotation_shape.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/joint_frames.hpp"

namespace screwjet {
namespace internal {

/// \brief Checks that m is a rigid transformation (finite, last row (0 0 0 1), R orthonormal
/// with det +1, within `tol`) and returns it with R projected onto SO(3).
template <typename S>
SE3Tpl<S> validatePose(const Matrix4<S>& m, const char* what, int index, S tol) {
  auto where = [&] { return index < 0 ? concat(what) : concat(what, "[", index, "]"); };
  if (!m.allFinite()) fail(where(), ": pose has non-finite entries");
  const Eigen::Matrix<S, 1, 4> last = m.template bottomRows<1>();
  if ((last - Eigen::Matrix<S, 1, 4>(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol) {
    fail(where(), ": last row of a rigid transformation must be (0, 0, 0, 1); got (", last(0), ", ",
         last(1), ", ", last(2), ", ", last(3), ")");
  }
  Matrix3<S> R = m.template topLeftCorner<3, 3>();
  const S ortho = (R.transpose() * R - Matrix3<S>::Identity()).cwiseAbs().maxCoeff();
  if (ortho > tol) {
    fail(where(), ": rotation block is not orthonormal (max |R^T R - I| = ", ortho, ", tolerance ",
         tol, ")");
  }
  if (R.determinant() <= S(0)) fail(where(), ": rotation block has det -1 (a reflection)");
  if (ortho > S(8) * std::numeric_limits<S>::epsilon()) {
    R = Eigen::Quaternion<S>(R).normalized().toRotationMatrix();  // nearest rotation, to O(tol^2)
  }
  return SE3Tpl<S>(R, m.template topRightCorner<3, 1>());
}

/// \brief The n one-DOF joints of a chain or a tree, each moving body r relative to body
/// parent(r) (the ground for -1), parent(r) < r: the body screws X_r, the spatial screws Y_r
/// at q = 0, the placements B_r (body r in its parent's frame at q_r = 0) and A_r (body r at
/// q = 0), the joint frames, kinds and pitches. ChainTpl and TreeTpl derive from it, so that
/// both set their joints up with the same code (and the same numbers).
template <typename Scalar>
class JointSetTpl {
 public:
  using SE3 = SE3Tpl<Scalar>;
  using Pose = Matrix4<Scalar>;

  /// Number of joints n (the length of q).
  int dof() const { return int(X_.cols()); }
  /// X_r: joint screws in their own body frames (6 x n).
  const Matrix6X<Scalar>& bodyScrews() const { return X_; }
  /// Y_r: joint screws in the spatial frame at q = 0 (6 x n).
  const Matrix6X<Scalar>& spatialScrewsAtZero() const { return Y_; }
  /// B_r: pose of body r relative to its parent body (body r - 1 on a chain) at q_r = 0.
  const SE3& relativePlacement(int r) const { return B_.at(std::size_t(r)); }
  /// A_r = C_r(0): pose of body r at q = 0.
  const SE3& referencePlacement(int r) const { return A_.at(std::size_t(r)); }
  JointType jointType(int i) const { return types_.at(std::size_t(i)); }
  /// Pitch h_i = w . v (0 for revolute and prismatic joints).
  Scalar pitch(int i) const { return pitches_.at(std::size_t(i)); }
  bool isPrismatic(int i) const { return types_[std::size_t(i)] == JointType::Prismatic; }

  /// G_r: joint r's frame in body r's frame, whose z axis is the joint axis (through the foot
  /// point of the axis), so that X_r = Ad(G_r) (e_z, h_r e_z), or Ad(G_r) (0, e_z) for a
  /// prismatic joint. The kinematics runs in these frames: one constant pose and one
  /// rotation about (or translation along) z per joint (model/joint_frames.hpp).
  const SE3& jointFrame(int r) const { return G_.at(std::size_t(r)); }
  /// G_parent^-1 B_r G_r: joint frame r in its parent's joint frame (the ground's frame for a
  /// root joint) at q_r = 0.
  const SE3& jointOffset(int r) const { return Bj_.at(std::size_t(r)); }
  /// Which exact zeros jointOffset(r).R has (forward kinematics skips their products).
  RotationShape offsetShape(int r) const {
    SCREWJET_ASSERT(r >= 0 && std::size_t(r) < offset_shapes_.size());
    return offset_shapes_[std::size_t(r)];
  }

 protected:
  JointSetTpl() = default;

  /// Validates every screw (the kind requested in `kinds`, if any), records kinds and
  /// pitches, and returns the normalised screws (X or Y, by the description).
  Matrix6X<Scalar> validateScrews(const Matrix6X<Scalar>& screws,
                                  const std::vector<JointType>& kinds,
                                  const Tolerances<Scalar>& tol) {
    const int n = int(screws.cols());
    Matrix6X<Scalar> out(6, n);
    types_.resize(std::size_t(n));
    pitches_.resize(std::size_t(n));
    for (int r = 0; r < n; ++r) {
      std::optional<JointType> requested;
      if (!kinds.empty()) requested = kinds[std::size_t(r)];
      const auto v = validateScrew<Scalar>(screws.col(r), r, requested, tol);
      out.col(r) = v.screw;
      types_[std::size_t(r)] = v.type;
      pitches_[std::size_t(r)] = v.pitch;
    }
    return out;
  }

  /// The body description, once X_ is set: checks the offsets B_r (n poses, counted by the
  /// caller) and sets A_r = A_parent B_r and Y_r = Ad(A_r) X_r.
  void placeFromOffsets(const std::vector<int>& parents,
                        const std::vector<Pose>& offsets,
                        const Tolerances<Scalar>& tol) {
    const int n = dof();
    B_.resize(std::size_t(n));
    A_.resize(std::size_t(n));
    Y_.resize(6, n);
    for (int r = 0; r < n; ++r) {
      const std::size_t k = std::size_t(r);
      B_[k] = validatePose<Scalar>(offsets[k], "offsets", r, tol.unit_norm);
      const int p = parents[k];
      A_[k] = p < 0 ? B_[k] : A_[std::size_t(p)] * B_[k];
      Y_.col(r) = A_[k].actScrew(X_.col(r));
    }
  }

  /// The spatial description, once Y_ is set: checks the body poses A_r (none: every one is
  /// `default_pose`) and sets X_r = Ad(A_r)^-1 Y_r and B_r = A_parent^-1 A_r.
  void placeFromPoses(const std::vector<int>& parents,
                      const std::vector<Pose>& body_poses,
                      const SE3& default_pose,
                      const Tolerances<Scalar>& tol) {
    const int n = int(Y_.cols());
    A_.resize(std::size_t(n));
    for (int r = 0; r < n; ++r) {
      A_[std::size_t(r)] =
          body_poses.empty()
              ? default_pose
              : validatePose<Scalar>(body_poses[std::size_t(r)], "body_poses", r, tol.unit_norm);
    }
    X_.resize(6, n);
    B_.resize(std::size_t(n));
    for (int r = 0; r < n; ++r) {
      const std::size_t k = std::size_t(r);
      X_.col(r) = A_[k].actInvScrew(Y_.col(r));
      const int p = parents[k];
      B_[k] = p < 0 ? A_[k] : A_[std::size_t(p)].inverse() * A_[k];
    }
  }

  /// The joint frames G_r, the offsets G_parent^-1 B_r G_r between them and their shapes,
  /// once X_ and B_ are set.
  void initJointFrames(const std::vector<int>& parents) {
    const int n = dof();
    G_.resize(std::size_t(n));
    Bj_.resize(std::size_t(n));
    offset_shapes_.resize(std::size_t(n));
    for (int r = 0; r < n; ++r)
      G_[std::size_t(r)] = jointFrameOf<Scalar>(X_.col(r), isPrismatic(r));
    for (int r = 0; r < n; ++r) {
      const int p = parents[std::size_t(r)];
      const SE3 previous = p < 0 ? SE3() : G_[std::size_t(p)].inverse();
      Bj_[std::size_t(r)] = previous * B_[std::size_t(r)] * G_[std::size_t(r)];
      offset_shapes_[std::size_t(r)] = rotationShape(Bj_[std::size_t(r)].R);
    }
  }

  Matrix6X<Scalar> X_, Y_;
  std::vector<SE3> B_, A_;
  std::vector<SE3> G_, Bj_;  // joint frames and the offsets between them
  std::vector<RotationShape> offset_shapes_;
  std::vector<JointType> types_;
  std::vector<Scalar> pitches_;
};

}  // namespace internal
}  // namespace screwjet
