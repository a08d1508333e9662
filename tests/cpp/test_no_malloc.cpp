// SPDX-License-Identifier: BSD-3-Clause
// "Preallocated" as a test: compute* and writeDense run with Eigen's malloc check switched off
// (EIGEN_RUNTIME_NO_MALLOC, set by tests/cpp/CMakeLists.txt) and with every global operator
// new counted.
//
// Eigen reports a forbidden allocation through eigen_assert, which a Release build (NDEBUG)
// compiles out; so this file supplies its own eigen_assert that records the failure (and
// lets Eigen carry on) instead of relying on assert().
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <new>

namespace nomalloc {
inline std::atomic<int> eigen_assert_failures{0};
inline const char* first_eigen_assert = nullptr;
inline void onEigenAssert(const char* what) {
  if (eigen_assert_failures.fetch_add(1) == 0) first_eigen_assert = what;
}
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
}  // namespace nomalloc

#define eigen_assert(x) ((x) ? static_cast<void>(0) : ::nomalloc::onEigenAssert(#x))

#include "test_utils.hpp"

#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "test_no_malloc must be compiled with EIGEN_RUNTIME_NO_MALLOC (see tests/cpp/CMakeLists.txt)"
#endif

// Replaceable global allocation functions: count every operator new while `counting` is set.
// (GCC's -Wmismatched-new-delete cannot tell a replaced pair from the builtin one.)
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(std::size_t size) {
  if (nomalloc::counting.load()) nomalloc::allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  if (nomalloc::counting.load()) nomalloc::allocations.fetch_add(1);
  const std::size_t a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return ::operator new(size, align);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 11
#pragma GCC diagnostic pop
#endif

namespace {

using namespace screwjet_test;
using screwjet::Chain;
using screwjet::Data;
using screwjet::kMaxOrder;

/// Forbids heap allocation (Eigen's check and the operator new counter) for its lifetime.
class NoAllocationScope {
 public:
  NoAllocationScope() {
    nomalloc::eigen_assert_failures = 0;
    nomalloc::first_eigen_assert = nullptr;
    nomalloc::allocations = 0;
    Eigen::internal::set_is_malloc_allowed(false);
    nomalloc::counting = true;
  }
  ~NoAllocationScope() { release(); }
  void release() {
    nomalloc::counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
  }
  NoAllocationScope(const NoAllocationScope&) = delete;
  NoAllocationScope& operator=(const NoAllocationScope&) = delete;
};

#define EXPECT_NO_ALLOCATION()                                                              \
  do {                                                                                      \
    EXPECT_EQ(nomalloc::eigen_assert_failures.load(), 0)                                    \
        << "Eigen: " << (nomalloc::first_eigen_assert ? nomalloc::first_eigen_assert : ""); \
    EXPECT_EQ(nomalloc::allocations.load(), 0) << "operator new calls";                     \
  } while (0)

// The guards are live: an Eigen heap matrix and a std::vector are both caught.
TEST(NoMalloc, GuardsDetectAllocations) {
  {
    NoAllocationScope scope;
    Eigen::MatrixXd m(20, 20);
    m.setZero();
    scope.release();
    EXPECT_GE(nomalloc::eigen_assert_failures.load(), 1);
  }
  {
    NoAllocationScope scope;
    std::vector<int>* v = new std::vector<int>(100, 1);
    scope.release();
    delete v;
    EXPECT_GE(nomalloc::allocations.load(), 2);
  }
  {
    NoAllocationScope scope;
    Eigen::Matrix<double, 6, 6> fixed = Eigen::Matrix<double, 6, 6>::Identity();
    fixed = fixed * fixed;
    scope.release();
    EXPECT_NO_ALLOCATION();
  }
}

// Data built at kMaxOrder in each frame (tip and a body target), then every compute* at every
// order and the dense export into a preallocated buffer, with allocation forbidden.
TEST(NoMalloc, ComputePathsDoNotAllocate) {
  const int n = 4;
  const auto spec = randomChainSpec(n, 1);
  const Chain chain = makeChain(spec);
  const Eigen::VectorXd q = randomConfiguration(n, 2);
  const Eigen::Vector4d q_fixed = q;
  std::vector<double> buffer(screwjet::denseScalarCount(n, kMaxOrder));
  for (Frame frame : kFrames) {
    for (int body : {-1, 1}) {
      SCOPED_TRACE(std::string(screwjet::frameName(frame)) + ", body " + std::to_string(body));
      Data data(chain, kMaxOrder, frame, body);
      Data fresh(chain, kMaxOrder, frame, body);
      {
        NoAllocationScope scope;
        screwjet::forwardKinematics(chain, data, q);
        screwjet::computeJointScrews(chain, data, q);
        screwjet::computeJointScrews(chain, data, q_fixed);
        for (int v = 1; v <= kMaxOrder; ++v) {
          screwjet::computeScrewDerivatives(chain, data, q, v);
          screwjet::writeDense(data.derivatives[std::size_t(v)], data.frame, data.active_joints, n,
                               v, buffer.data());
        }
        screwjet::computeScrewDerivatives<kMaxOrder>(chain, data, q);
        scope.release();
        EXPECT_NO_ALLOCATION();
      }
      // The work was real: same numbers as an unguarded run.
      screwjet::computeScrewDerivatives(chain, fresh, q, kMaxOrder);
      for (int v = 1; v <= kMaxOrder; ++v) {
        EXPECT_MATRIX_NEAR(data.derivatives[std::size_t(v)], fresh.derivatives[std::size_t(v)],
                           0.0);
      }
      EXPECT_GT(data.derivatives[1].norm(), 0.0);
      EXPECT_EQ(std::vector<double>(
                    buffer.begin(),
                    buffer.begin() + std::ptrdiff_t(screwjet::denseScalarCount(n, kMaxOrder))),
                screwjet::denseScrewDerivative(fresh, kMaxOrder));
    }
  }
}

// Repeated calls at changing q reuse the same buffers.
TEST(NoMalloc, RepeatedCallsDoNotAllocate) {
  const Chain chain = makeChain(randomChainSpec(6, 3));
  Data spatial(chain, 3, Frame::Spatial), body(chain, 3, Frame::Body),
      hybrid(chain, 3, Frame::Hybrid);
  Eigen::VectorXd q = randomConfiguration(6, 4);
  NoAllocationScope scope;
  for (int t = 0; t < 20; ++t) {
    q(t % 6) += 0.1;
    screwjet::computeScrewDerivatives(chain, spatial, q, 3);
    screwjet::computeScrewDerivatives(chain, body, q, 2);
    screwjet::computeScrewDerivatives<3>(chain, hybrid, q);
  }
  scope.release();
  EXPECT_NO_ALLOCATION();
}

// The tree: whole-tree forward kinematics, the Jacobians of several targets, a path's
// configuration gather, its screw derivatives and their dense export in tree joint numbers.
TEST(NoMalloc, TreeComputePathsDoNotAllocate) {
  const int n = 6;
  const auto spec = randomChainSpec(n, 4);
  const std::vector<int> parents{-1, 0, 1, 0, 3, -1};
  const screwjet::Tree tree = screwjet::Tree::fromSpatial(spec.screws, parents, spec.body_poses,
                                                          spec.kinds, {}, {{"hand", 4, spec.home}});
  const Eigen::VectorXd q = randomConfiguration(n, 5);
  const std::vector<screwjet::TreeTarget> targets{screwjet::TreeTarget::frame(tree, 0),
                                                  screwjet::TreeTarget::onBody(tree, 2),
                                                  screwjet::TreeTarget::onBody(tree, 5)};
  screwjet::TreeData fk(tree);
  screwjet::TreeJacobiansData jacobians(tree, int(targets.size()));
  const screwjet::TreePath path = screwjet::TreePath::of(tree, targets[0]);
  Eigen::VectorXd qp(path.chain.dof());
  std::vector<double> buffer(screwjet::denseScalarCount(n, 3));
  for (Frame frame : kFrames) {
    SCOPED_TRACE(screwjet::frameName(frame));
    Data data(path.chain, 3, frame);
    NoAllocationScope scope;
    screwjet::computeTreeForwardKinematics(tree, fk, q);
    screwjet::computeTreeJacobians(tree, jacobians, q, targets, frame);
    path.gather(q, qp);
    screwjet::computeScrewDerivatives(path.chain, data, qp, 3);
    for (int v = 1; v <= 3; ++v)
      path.writeDense(data.derivatives[std::size_t(v)], frame, v, buffer.data());
    scope.release();
    EXPECT_NO_ALLOCATION();
    EXPECT_GT(jacobians.jacobians[0].norm(), 0.0);
  }
}

}  // namespace

namespace {

using namespace screwjet_test;

// A Watt-type planar six-bar (two loops: the four-bar 0-1-2-3, the dyad 2-4-5 to ground)
// closed away from q = 0 by the Newton solver (which may allocate: it is not a kernel).
screwjet::Mechanism sixBarMechanism() {
  const double pts[7][2] = {{0, 0},     {0.3, 1.1}, {1.6, 1.3}, {1.9, 0.1},
                            {1.2, 2.2}, {2.6, 2.7}, {3.1, 0.4}};
  Mat6X screws(6, 7);
  for (int i = 0; i < 7; ++i) {
    const Vec3 z(0, 0, 1), p(pts[i][0], pts[i][1], 0);
    screws.col(i) << z, p.cross(z);
  }
  return screwjet::Mechanism({{0, 1}, {1, 2}, {2, 3}, {3, 0}, {2, 4}, {4, 5}, {5, 0}}, screws);
}

// Two closed configurations of the six-bar, its crank held at 0.2 and at -0.3.
std::pair<Eigen::VectorXd, Eigen::VectorXd> closedSixBarPair(const screwjet::Mechanism& mech) {
  std::vector<bool> crank_held(7, false);
  crank_held[0] = true;
  Eigen::VectorXd guess = Eigen::VectorXd::Zero(7);
  guess(0) = 0.2;
  Eigen::VectorXd q1 = screwjet::closeMechanism(mech, guess, crank_held);
  guess(0) = -0.3;
  return {q1, screwjet::closeMechanism(mech, guess, crank_held)};
}

// The closure kernels with a pre-built MechanismData: residual, constraint Jacobian and the
// closure check, repeated at changing closed configurations, allocate nothing.
TEST(NoMalloc, MechanismClosureKernelsDoNotAllocate) {
  const screwjet::Mechanism mech = sixBarMechanism();
  const auto [q1, q2] = closedSixBarPair(mech);
  screwjet::MechanismData data(mech), fresh(mech);
  {
    NoAllocationScope scope;
    for (int t = 0; t < 10; ++t) {
      const Eigen::VectorXd& q = t % 2 ? q1 : q2;
      screwjet::computeClosureResidual(mech, data, q);
      screwjet::computeConstraintJacobian(mech, data, q);
      screwjet::internal::checkMechanismClosed(mech, data, 1e-9);
    }
    scope.release();
    EXPECT_NO_ALLOCATION();
  }
  // The work was real: the same numbers as an unguarded run, and a Jacobian of rank 6 (the
  // two planar loops' 3 + 3 independent constraints).
  screwjet::computeConstraintJacobian(mech, fresh, q1);
  EXPECT_MATRIX_NEAR(data.jacobian, fresh.jacobian, 0.0);
  EXPECT_LT(data.residual.cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(Eigen::JacobiSVD<Eigen::MatrixXd>(data.jacobian).setThreshold(1e-9).rank(), 6);
}

// The closure derivatives to order 3 on a pre-built ClosureDerivativesData (the six-bar's two
// loops, the crank as input, the outer link as output body) at changing closed
// configurations: constraint Jacobian, closure check, the SVD of the passive block and every
// order's solve allocate nothing.
TEST(NoMalloc, ClosureDerivativesDoNotAllocate) {
  const screwjet::Mechanism mech = sixBarMechanism();
  const auto [q1, q2] = closedSixBarPair(mech);
  const Eigen::Matrix<double, 3, 1> crank(0.7, -0.4, 1.3);  // q0', q0'', q0'''
  const std::vector<int> inputs{0};
  const int output = 5;
  screwjet::ClosureDerivativesData data(mech, inputs, 3, output);
  {
    NoAllocationScope scope;
    for (int t = 0; t < 6; ++t)
      screwjet::computeClosureDerivatives(mech, data, t % 2 ? q1 : q2, crank);
    scope.release();
    EXPECT_NO_ALLOCATION();
  }
  // The work was real: the allocating form agrees, the passive joints move, and the order-1
  // rates satisfy J q' = 0.
  const auto fresh = screwjet::computeClosureDerivatives(mech, q1, inputs, crank, output);
  EXPECT_MATRIX_NEAR(data.joints, fresh.joints, 0.0);
  EXPECT_MATRIX_NEAR(data.output_twists, fresh.output_twists, 0.0);
  EXPECT_GT(data.joints.row(0).tail(6).norm(), 0.1);
  EXPECT_GT(data.output_twists.norm(), 0.1);
  screwjet::MechanismData closure(mech);
  screwjet::computeConstraintJacobian(mech, closure, q1);
  EXPECT_LT((closure.jacobian * data.joints.row(0).transpose()).norm(), 1e-12);
}

}  // namespace
