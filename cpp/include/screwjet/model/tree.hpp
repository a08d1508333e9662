// SPDX-License-Identifier: BSD-3-Clause
// TreeTpl: an immutable kinematic tree of one-DOF joints, fixed base (MATH.md §2, §8).
#pragma once

#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "screwjet/config.hpp"
#include "screwjet/core/errors.hpp"
#include "screwjet/core/joint.hpp"
#include "screwjet/core/se3.hpp"
#include "screwjet/core/types.hpp"
#include "screwjet/model/chain.hpp"
#include "screwjet/model/joint_set.hpp"

namespace screwjet {

/// A named frame fixed on a body of a tree: a URDF link, a tool point, a sensor.
template <typename Scalar>
struct TreeFrameTpl {
  std::string name;
  int body = -1;             ///< the joint whose body carries the frame; -1 for the ground
  SE3Tpl<Scalar> placement;  ///< the frame's pose in that body's frame (or the ground's)
};

/// \brief An immutable tree of n one-DOF joints on a fixed base (MATH.md §8).
///
/// Joint r moves body r relative to body parent(r) (the ground for parent -1), with
/// parent(r) < r, so that the joints are numbered from the root outwards and q is indexed by
/// joint number. Body r's pose is C_r = C_parent(r) B_r exp(X_r q_r), with X_r the body screw in
/// body r's frame and B_r the placement of body r in its parent's frame at q_r = 0. The serial
/// chain is the tree whose parents are r - 1; `path(b)` is the chain of joints that move body b
/// (its support), and every derivative on a tree is the chain derivative of a target's path,
/// placed in the tree's joint numbering. Named frames (URDF links) sit on bodies.
/// Immutable after construction: one tree may be shared by any number of threads. The joints'
/// set-up and accessors are the chain's (internal::JointSetTpl).
template <typename Scalar_>
class TreeTpl : public internal::JointSetTpl<Scalar_> {
  using Base = internal::JointSetTpl<Scalar_>;

 public:
  using Scalar = Scalar_;
  using SE3 = SE3Tpl<Scalar>;
  using Pose = Matrix4<Scalar>;
  using Frame = TreeFrameTpl<Scalar>;

  /// \brief Tree from the body-fixed description.
  /// \param[in] screws   X_r, 6 x n, joint screws in body r's own frame.
  /// \param[in] parents  n joint numbers, parents[r] in -1..r-1 (-1: the ground).
  /// \param[in] offsets  B_r, body r's pose in its parent body's frame at q_r = 0 (n poses).
  /// \param[in] kinds    optional joint kinds, checked against the screws (else inferred).
  /// \param[in] joint_names  optional, n distinct names (default "joint0", "joint1", ...).
  /// \param[in] frames   optional named frames (body in -1..n-1); names distinct from each other.
  /// \throws std::invalid_argument naming the argument and the entry at fault.
  static TreeTpl fromBody(const Matrix6X<Scalar>& screws,
                          const std::vector<int>& parents,
                          const std::vector<Pose>& offsets,
                          const std::vector<JointType>& kinds = {},
                          std::vector<std::string> joint_names = {},
                          const std::vector<std::tuple<std::string, int, Pose>>& frames = {},
                          const Tolerances<Scalar>& tol = {}) {
    TreeTpl t;
    const int n = t.init(screws, parents, kinds, std::move(joint_names), tol, t.X_);
    if (int(offsets.size()) != n) {
      internal::fail("offsets: expected ", n, " poses (one per joint), got ", offsets.size());
    }
    t.placeFromOffsets(t.parents_, offsets, tol);
    t.finish(frames, tol);
    return t;
  }

  /// \brief Tree from the spatial description: Y_r, the joint screws in the spatial frame at
  /// q = 0, and A_r, each body's pose at q = 0 (identity by default: every body frame at the
  /// base frame at q = 0).
  static TreeTpl fromSpatial(const Matrix6X<Scalar>& screws,
                             const std::vector<int>& parents,
                             const std::vector<Pose>& body_poses = {},
                             const std::vector<JointType>& kinds = {},
                             std::vector<std::string> joint_names = {},
                             const std::vector<std::tuple<std::string, int, Pose>>& frames = {},
                             const Tolerances<Scalar>& tol = {}) {
    TreeTpl t;
    const int n = t.init(screws, parents, kinds, std::move(joint_names), tol, t.Y_);
    if (!body_poses.empty() && int(body_poses.size()) != n) {
      internal::fail("body_poses: expected ", n, " poses (one per joint), got ", body_poses.size());
    }
    t.placeFromPoses(t.parents_, body_poses, SE3(), tol);
    t.finish(frames, tol);
    return t;
  }

  /// \brief The serial chain as a tree: parents r - 1, the chain's bodies and a frame "tip"
  /// for its tip.
  static TreeTpl fromChain(const ChainTpl<Scalar>& chain) {
    const int n = chain.dof();
    std::vector<int> parents(static_cast<std::size_t>(n));
    std::vector<Pose> offsets(static_cast<std::size_t>(n));
    std::vector<JointType> kinds(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      parents[std::size_t(r)] = r - 1;
      offsets[std::size_t(r)] = chain.relativePlacement(r).homogeneous();
      kinds[std::size_t(r)] = chain.jointType(r);
    }
    return fromBody(chain.bodyScrews(), parents, offsets, kinds, {},
                    {{"tip", n - 1, chain.tip().homogeneous()}});
  }

  /// The joint whose body carries body r (-1: the ground).
  int parent(int r) const { return parents_.at(std::size_t(r)); }
  const std::vector<int>& parents() const { return parents_; }
  /// The joints that move body r, root first, r last (r's support, in increasing order).
  const std::vector<int>& support(int r) const { return supports_.at(std::size_t(r)); }
  /// The joints whose parent is r (-1: the joints on the ground), increasing.
  const std::vector<int>& children(int r) const { return children_.at(std::size_t(r + 1)); }
  /// Joints without children: the ends of the tree's branches.
  const std::vector<int>& leaves() const { return leaves_; }
  const std::vector<std::string>& jointNames() const { return joint_names_; }
  const std::vector<Frame>& frames() const { return frames_; }

  /// The index in frames() of the frame called `name`; throws std::invalid_argument naming
  /// `name` if there is none.
  int frameIndex(const std::string& name) const {
    for (std::size_t f = 0; f < frames_.size(); ++f) {
      if (frames_[f].name == name) return int(f);
    }
    internal::fail("body: no frame (link) called '", name, "' in this tree (", frames_.size(),
                   " frames)");
  }

  /// \brief The serial chain of body `body`'s support, with the tip at `tip` (a pose in body
  /// `body`'s frame): its joint k is tree joint support(body)[k], and its kinematics is the
  /// tree's for that target. \throws std::invalid_argument for a body out of range.
  ChainTpl<Scalar> path(int body, const SE3& tip = SE3()) const {
    if (body < 0 || body >= this->dof()) {
      internal::fail("body: expected a body index in 0..", this->dof() - 1, ", got ", body);
    }
    const std::vector<int>& joints = support(body);
    const int m = int(joints.size());
    Matrix6X<Scalar> screws(6, m);
    std::vector<Pose> offsets(static_cast<std::size_t>(m));
    std::vector<JointType> kinds(static_cast<std::size_t>(m));
    for (int k = 0; k < m; ++k) {
      const int r = joints[std::size_t(k)];
      screws.col(k) = X_.col(r);
      kinds[std::size_t(k)] = types_[std::size_t(r)];
      // Between consecutive path joints the offset is the parent's (they are parent and child).
      offsets[std::size_t(k)] = B_[std::size_t(r)].homogeneous();
    }
    return ChainTpl<Scalar>::fromBody(screws, offsets, tip.homogeneous(), kinds);
  }

 private:
  TreeTpl() = default;

  // Checks the topology, the screws (validated into `screws_out`: X_ or Y_, by the
  // description) and the joint names; returns n.
  int init(const Matrix6X<Scalar>& screws,
           const std::vector<int>& parents,
           const std::vector<JointType>& kinds,
           std::vector<std::string> joint_names,
           const Tolerances<Scalar>& tol,
           Matrix6X<Scalar>& screws_out) {
    const int n = int(screws.cols());
    if (n < 1) internal::fail("screws: a tree needs at least one joint; got shape (6, 0)");
    if (int(parents.size()) != n) {
      internal::fail("parents: expected ", n, " entries (one per joint), got ", parents.size());
    }
    if (!kinds.empty() && int(kinds.size()) != n) {
      internal::fail("kinds: expected ", n, " joint kinds, got ", kinds.size());
    }
    for (int r = 0; r < n; ++r) {
      const int p = parents[std::size_t(r)];
      if (p < -1 || p >= r) {
        internal::fail("parents[", r, "]: expected a joint number in -1..", r - 1,
                       " (parents come before their children), got ", p);
      }
    }
    parents_ = parents;
    screws_out = this->validateScrews(screws, kinds, tol);
    if (joint_names.empty()) {
      for (int r = 0; r < n; ++r) joint_names.push_back(internal::concat("joint", r));
    }
    if (int(joint_names.size()) != n) {
      internal::fail("joint_names: expected ", n, " names, got ", joint_names.size());
    }
    for (int r = 0; r < n; ++r) {
      for (int k = 0; k < r; ++k) {
        if (joint_names[std::size_t(k)] == joint_names[std::size_t(r)]) {
          internal::fail("joint_names[", r, "]: '", joint_names[std::size_t(r)],
                         "' is already the name of joint ", k);
        }
      }
    }
    joint_names_ = std::move(joint_names);
    return n;
  }

  // Topology tables, joint frames and the named frames, once X_, B_ are set.
  void finish(const std::vector<std::tuple<std::string, int, Pose>>& frames,
              const Tolerances<Scalar>& tol) {
    const int n = this->dof();
    supports_.assign(std::size_t(n), {});
    children_.assign(std::size_t(n) + 1, {});
    for (int r = 0; r < n; ++r) {
      const int p = parents_[std::size_t(r)];
      if (p >= 0) supports_[std::size_t(r)] = supports_[std::size_t(p)];
      supports_[std::size_t(r)].push_back(r);
      children_[std::size_t(p + 1)].push_back(r);
    }
    leaves_.clear();
    for (int r = 0; r < n; ++r) {
      if (children_[std::size_t(r) + 1].empty()) leaves_.push_back(r);
    }
    this->initJointFrames(parents_);
    frames_.clear();
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const auto& [name, body, placement] = frames[f];
      if (body < -1 || body >= n) {
        internal::fail("frames[", f, "] ('", name,
                       "'): body must be -1 (the ground) or a joint in 0..", n - 1, ", got ", body);
      }
      for (const Frame& other : frames_) {
        if (other.name == name)
          internal::fail("frames[", f, "]: the name '", name, "' is used twice");
      }
      frames_.push_back(Frame{
          name, body, internal::validatePose<Scalar>(placement, "frames", int(f), tol.unit_norm)});
    }
  }

  std::vector<int> parents_;
  std::vector<std::vector<int>> supports_, children_;
  std::vector<int> leaves_;
  std::vector<std::string> joint_names_;
  std::vector<Frame> frames_;
  using Base::B_;
  using Base::types_;
  using Base::X_;
  using Base::Y_;
};

using Tree = TreeTpl<double>;

}  // namespace screwjet
