// SPDX-License-Identifier: BSD-3-Clause
// The one dense exporter (algorithm/dense.hpp) for every compact pattern, the one order check
// (core/order.hpp) and the public entries the bindings call instead of internal kernels.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test_utils.hpp"

namespace {

using namespace screwjet_test;
using screwjet::CompactPattern;
using screwjet::DenseExporter;

using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

RowBlock randomBlock(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RowBlock b(rows, cols);
  for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = u(rng);
  return b;
}

// The dense tensor of a multiset block computed here: D[r, a_1..a_v] is the column of the
// sorted a among the colex-ordered multisets of 0..active-1 (allMultisets, sorted by
// colexLess), zero when an index is >= active.
std::vector<double> multisetDenseReference(const RowBlock& block, int active, int n, int v) {
  std::vector<std::vector<int>> columns = allMultisets(v, 0, active - 1);
  std::sort(columns.begin(), columns.end(), colexLess);
  std::size_t slice = 1;
  for (int k = 0; k < v; ++k) slice *= std::size_t(n);
  std::vector<double> out(std::size_t(block.rows()) * slice, 0.0);
  std::vector<int> a(static_cast<std::size_t>(v));
  for (std::size_t p = 0; p < slice; ++p) {
    std::size_t x = p;
    for (int k = v - 1; k >= 0; --k) {
      a[std::size_t(k)] = int(x % std::size_t(n));
      x /= std::size_t(n);
    }
    std::vector<int> sorted = a;
    std::sort(sorted.begin(), sorted.end());
    if (sorted.back() >= active) continue;
    const auto c = std::find(columns.begin(), columns.end(), sorted) - columns.begin();
    for (Eigen::Index r = 0; r < block.rows(); ++r) out[std::size_t(r) * slice + p] = block(r, c);
  }
  return out;
}

TEST(DenseExport, MultisetBlocksMatchAnIndependentExpansion) {
  for (int n : {1, 3, 5}) {
    for (int active = 1; active <= n; active += 2) {
      for (int v = 1; v <= 3; ++v) {
        const CompactPattern p = CompactPattern::multisets(active, n, v);
        ASSERT_EQ(p.columns(), std::int64_t(allMultisets(v, 0, active - 1).size()));
        for (Eigen::Index rows : {Eigen::Index(16), Eigen::Index(n) * n}) {
          const RowBlock block =
              randomBlock(rows, p.columns(), unsigned(n * 100 + v * 10 + active));
          const std::vector<double> want = multisetDenseReference(block, active, n, v);
          const DenseExporter table(p), enumerating(p, -1.0L);
          ASSERT_TRUE(table.hasTable());
          ASSERT_FALSE(enumerating.hasTable());
          ASSERT_EQ(table.denseScalars(rows), want.size());
          std::vector<double> got(want.size(), std::nan(""));  // every scalar is written
          table.write(block, got.data());
          EXPECT_EQ(got, want) << "table n " << n << " active " << active << " v " << v;
          std::fill(got.begin(), got.end(), std::nan(""));
          enumerating.write(block.data(), rows, got.data());
          EXPECT_EQ(got, want) << "enumeration n " << n << " active " << active << " v " << v;
        }
      }
    }
  }
}

TEST(DenseExport, ScrewBlocksAreTheSameThroughEveryPath) {
  const auto spec = randomChainSpec(5, 7);
  const screwjet::Chain chain = makeChain(spec);
  const Eigen::VectorXd q = randomConfiguration(5, 8);
  for (Frame frame : kFrames) {
    for (int body : {-1, 2}) {
      screwjet::Data data(chain, 3, frame, body);
      screwjet::computeScrewDerivatives(chain, data, q, 3);
      for (int v = 1; v <= 3; ++v) {
        const std::vector<double> want = screwjet::denseScrewDerivative(data, v);
        const CompactPattern p = CompactPattern::screwEntries(frame, data.active_joints, 5, v);
        for (long double table_bytes : {-1.0L, 1e9L}) {
          const DenseExporter exporter(p, table_bytes);
          std::vector<double> got(exporter.denseScalars(6), std::nan(""));
          exporter.write(data.derivatives[std::size_t(v)], got.data());
          EXPECT_EQ(got, want) << frameName(frame) << " body " << body << " v " << v;
        }
      }
    }
  }
}

TEST(DenseExport, PatternsCheckTheirArguments) {
  EXPECT_INVALID_ARGUMENT(CompactPattern::multisets(2, 3, 0), "order: expected an int in 1..");
  EXPECT_INVALID_ARGUMENT(CompactPattern::multisets(4, 3, 1), "expected 1 <= active <= n");
  EXPECT_INVALID_ARGUMENT(CompactPattern::screwEntries(Frame::Body, 0, 3, 1),
                          "expected 1 <= active <= n");
}

TEST(OrderCheck, OneWordingEverywhere) {
  EXPECT_NO_THROW(screwjet::checkOrder(1));
  EXPECT_NO_THROW(screwjet::checkOrder(screwjet::kMaxOrder));
  const std::string tag = " (screwjet.MAX_ORDER), got ";
  EXPECT_INVALID_ARGUMENT(
      screwjet::checkOrder(0),
      "order: expected an int in 1.." + std::to_string(screwjet::kMaxOrder) + tag + "0");
  EXPECT_INVALID_ARGUMENT(screwjet::checkOrder(5, 0, 3, "max_order"),
                          "max_order: expected an int in 0..3, got 5");
  // Workspaces, compute functions and the runtime dispatch all say it the same way.
  const screwjet::Chain chain = makeChain(randomChainSpec(3, 1));
  EXPECT_INVALID_ARGUMENT(screwjet::Data(chain, -1), "order: expected an int in 0..");
  EXPECT_INVALID_ARGUMENT(screwjet::TimeData(chain, screwjet::kMaxOrder + 1),
                          "order: expected an int in 0..");
  EXPECT_INVALID_ARGUMENT(screwjet::FkData(chain, 0), "order: expected an int in 1..");
  EXPECT_INVALID_ARGUMENT(screwjet::DynamicsData(chain, 0, -2), "order: expected an int in 0..");
  EXPECT_INVALID_ARGUMENT(screwjet::screwDerivatives(chain, Eigen::VectorXd::Zero(3), 0),
                          "order: expected an int in 1..");
}

TEST(PublicEntries, TargetPoseIsTheForwardKinematicsTarget) {
  const screwjet::Chain chain = makeChain(randomChainSpec(6, 3));
  const Eigen::VectorXd q = randomConfiguration(6, 4);
  for (int body : {-1, 0, 3}) {
    screwjet::Data a(chain, 0, Frame::Spatial, body), b(chain, 0, Frame::Spatial, body);
    screwjet::computeTargetPose(chain, a, q);
    screwjet::forwardKinematics(chain, b, q);
    EXPECT_EQ(a.target.homogeneous(), b.target.homogeneous()) << "body " << body;
  }
  screwjet::Data d(chain, 0);
  EXPECT_INVALID_ARGUMENT(screwjet::computeTargetPose(chain, d, Eigen::VectorXd::Zero(5)),
                          "q: expected 6 joint values, got 5");
  Eigen::VectorXd bad = q;
  bad(2) = std::nan("");
  EXPECT_INVALID_ARGUMENT(screwjet::computeTargetPose(chain, d, bad), "q: contains NaN or inf");
}

TEST(PublicEntries, EveryBodyTwistDerivativesMatchOneBodyAtATime) {
  const int n = 5, k = 3;
  const screwjet::Chain chain = makeChain(randomChainSpec(n, 11));
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  screwjet::RowMatrixX<double> qs(k + 2, n);
  for (Eigen::Index i = 0; i < qs.size(); ++i) qs.data()[i] = u(rng);
  for (Frame frame : kFrames) {
    screwjet::TimeData all(chain, k, frame);
    int calls = 0;
    screwjet::computeEveryBodyTwistDerivatives(chain, all, qs, [&](int r, const auto& twists) {
      ++calls;
      screwjet::TimeData one(chain, k, frame, r);
      screwjet::computeTwistDerivatives(chain, one, qs);
      EXPECT_MATRIX_NEAR(Eigen::MatrixXd(twists), Eigen::MatrixXd(one.twists.leftCols(k + 1)),
                         1e-12 * (1 + one.twists.cwiseAbs().maxCoeff()));
    });
    EXPECT_EQ(calls, n);
    screwjet::TimeData targeted(chain, k, frame, 1);
    EXPECT_INVALID_ARGUMENT(
        screwjet::computeEveryBodyTwistDerivatives(chain, targeted, qs, [](int, const auto&) {}),
        "expected a TimeData for the tip");
  }
}

TEST(PublicEntries, CheckedPosesAndJointExponentials) {
  Mat4 T = Mat4::Identity();
  T(0, 3) = 1.5;
  EXPECT_EQ(screwjet::rigidPose<double>(T).homogeneous(), T);
  T(3, 0) = 0.5;
  EXPECT_INVALID_ARGUMENT(screwjet::rigidPose<double>(T, "home"), "home: last row");
  // A revolute screw about z through (1, 0, 0): exp turns the origin onto a circle about it.
  Vec6 X;
  X << 0, 0, 1, 0, -1, 0;
  const Mat4 E = screwjet::expJointScrew<double>(X, M_PI).homogeneous();
  EXPECT_MATRIX_NEAR(Eigen::Vector3d(E.topRightCorner<3, 1>()), Eigen::Vector3d(2, 0, 0), 1e-15);
  EXPECT_INVALID_ARGUMENT(screwjet::expJointScrew<double>(Vec6::Zero(), 1.0), "zero screw");
  EXPECT_INVALID_ARGUMENT(screwjet::expJointScrew<double>(X, std::nan("")),
                          "t: expected a finite real number");
}

}  // namespace
