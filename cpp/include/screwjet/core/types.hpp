// SPDX-License-Identifier: BSD-3-Clause
// Scalar-templated Eigen aliases used throughout screwjet.
#pragma once

#include <Eigen/Core>

namespace screwjet {

template <typename S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Vector6 = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Matrix4 = Eigen::Matrix<S, 4, 4>;
template <typename S>
using Matrix6 = Eigen::Matrix<S, 6, 6>;
/// A set of screws, one (w, v) screw per column (MATH.md §1).
template <typename S>
using Matrix6X = Eigen::Matrix<S, 6, Eigen::Dynamic>;
/// A set of screws stored component-major (row-major 6 x m): each of the six components is
/// one contiguous row, so the derivative kernels stream through entries with SIMD.
template <typename S>
using Block6 = Eigen::Matrix<S, 6, Eigen::Dynamic, Eigen::RowMajor>;
/// A set of points or vectors, one per column.
template <typename S>
using Matrix3X = Eigen::Matrix<S, 3, Eigen::Dynamic>;
template <typename S>
using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
/// Row-major dynamic matrix: the layout of a C-ordered numpy batch.
template <typename S>
using RowMatrixX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// The three frames a screw or twist can be written in (MATH.md §3).
/// Spatial = Pinocchio WORLD, Body = LOCAL, Hybrid = LOCAL_WORLD_ALIGNED.
enum class Frame { Spatial, Body, Hybrid };

inline const char* frameName(Frame f) {
  switch (f) {
    case Frame::Spatial:
      return "spatial";
    case Frame::Body:
      return "body";
    case Frame::Hybrid:
      return "hybrid";
  }
  return "?";
}

}  // namespace screwjet
