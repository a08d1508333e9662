// SPDX-License-Identifier: BSD-3-Clause
// Pinocchio C++ baseline for order 1 on the same chains as bench_screw_derivatives
// (optional target: built only when Pinocchio's headers are found, e.g. in the pin wheel).
//   PinJointJacobians/<chain>            computeJointJacobians(model, data, q)
//   PinKinematicHessians/<chain>         computeJointKinematicHessians(model, data, q)
//                                        (joint Jacobians + all Hessians, WORLD, in data)
//   PinKinematicHessians/<chain>/<rf>    the same + getJointKinematicHessian(last joint, rf)
// Compare with JointScrews/<chain>/spatial and ScrewDerivatives/<chain>/<frame>/order:1.
// Pinocchio's templates are compiled here, with the flags of the screwjet benchmark.
#include <benchmark/benchmark.h>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "bench_models.hpp"

namespace {

using screwjet_bench::Model;

// The same mechanism as the screwjet chain, one JointModelRZ per joint. A body screw that is
// not (0, 0, 1, 0, 0, 0) (standard DH puts body r's frame on joint r + 1's axis) gets a joint
// frame G_r on its axis: C_r G_r = C_{r-1} G_{r-1} (G_{r-1}^-1 B_r G_r) exp(Z q_r).
pinocchio::Model pinocchioModel(const screwjet::Chain& chain, bool* exact) {
  pinocchio::Model model;
  const int n = chain.dof();
  *exact = true;
  pinocchio::SE3 prev = pinocchio::SE3::Identity();
  pinocchio::JointIndex parent = 0;
  for (int r = 0; r < n; ++r) {
    const Eigen::Matrix<double, 6, 1> X = chain.bodyScrews().col(r);
    const Eigen::Vector3d w = X.head<3>(), v = X.tail<3>();
    pinocchio::SE3 G = pinocchio::SE3::Identity();
    if ((X - (Eigen::Matrix<double, 6, 1>() << 0, 0, 1, 0, 0, 0).finished()).norm() > 1e-12) {
      *exact = false;
      const Eigen::Vector3d a =
          std::abs(w.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d x = (a - a.dot(w) * w).normalized();
      Eigen::Matrix3d R;
      R << x, w.cross(x), w;
      G = pinocchio::SE3(R, w.cross(v));
    }
    const auto& B = chain.relativePlacement(r);
    const pinocchio::SE3 placement = prev.inverse() * pinocchio::SE3(B.R, B.p) * G;
    parent = model.addJoint(parent, pinocchio::JointModelRZ(), placement,
                            "joint" + std::to_string(r));
    model.appendBodyToJoint(parent, pinocchio::Inertia::Identity(), pinocchio::SE3::Identity());
    prev = G;
  }
  return model;
}

struct PinSetup {
  pinocchio::Model model;
  pinocchio::Data data;
  Eigen::VectorXd q;
  explicit PinSetup(const Model& m) : q(m.q) {
    bool exact = true;
    model = pinocchioModel(m.chain, &exact);
    data = pinocchio::Data(model);
  }
};

void jointJacobians(benchmark::State& state, const Model* m) {
  PinSetup s(*m);
  for (auto _ : state) {
    pinocchio::computeJointJacobians(s.model, s.data, s.q);
    benchmark::DoNotOptimize(s.data.J.data());
    benchmark::ClobberMemory();
  }
  state.counters["n"] = m->chain.dof();
}

void hessians(benchmark::State& state, const Model* m, int rf) {
  PinSetup s(*m);
  const int n = m->chain.dof();
  pinocchio::Tensor<double, 3> H(6, n, n);
  H.setZero();
  for (auto _ : state) {
    pinocchio::computeJointKinematicHessians(s.model, s.data, s.q);
    if (rf >= 0) {
      pinocchio::getJointKinematicHessian(s.model, s.data, pinocchio::JointIndex(n),
                                          pinocchio::ReferenceFrame(rf), H);
      benchmark::DoNotOptimize(H.data());
    }
    benchmark::DoNotOptimize(s.data.kinematic_hessians.data());
    benchmark::ClobberMemory();
  }
  state.counters["n"] = n;
  state.counters["entries"] = double(n) * (n - 1) / 2;  // distinct spatial entries, as screwjet
}

// Pinocchio's Jacobian and WORLD Hessian against screwjet's spatial order 1, rows (v, w):
// H(k, i, j) = d J_i / dq_j; screwjet's entry (i; b), b < i, is d S_i / dq_b.
double check(const Model& m) {
  PinSetup s(m);
  const int n = m.chain.dof();
  pinocchio::computeJointKinematicHessians(s.model, s.data, s.q);
  pinocchio::Tensor<double, 3> H(6, n, n);
  H.setZero();
  pinocchio::getJointKinematicHessian(s.model, s.data, pinocchio::JointIndex(n), pinocchio::WORLD,
                                      H);
  screwjet::Data d(m.chain, 1, screwjet::Frame::Spatial);
  screwjet::computeScrewDerivatives(m.chain, d, m.q, 1);
  const auto index = screwjet::derivativeIndex(screwjet::Frame::Spatial, n, 1);
  double err = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 6; ++k)
      err = std::max(err, std::abs(s.data.J(k, i) - d.spatial_screws((k + 3) % 6, i)));
  Eigen::Tensor<double, 3> Hs(6, n, n);
  Hs.setZero();
  for (Eigen::Index c = 0; c < index.rows(); ++c)
    for (int k = 0; k < 6; ++k)
      Hs((k + 3) % 6, int(index(c, 0)), int(index(c, 1))) = d.derivatives[1](k, c);
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) err = std::max(err, std::abs(H(k, i, j) - Hs(k, i, j)));
  return err;
}

}  // namespace

int main(int argc, char** argv) {
  static const std::vector<Model> all = screwjet_bench::models();
  for (const Model& m : all) {
    const double err = check(m);
    std::fprintf(stderr, "check %s: max |Pinocchio - screwjet| (Jacobian, WORLD Hessian) = %.2g\n",
                 m.name.c_str(), err);
    if (!(err < 1e-10)) return 2;
  }
  for (const Model& m : all) {
    benchmark::RegisterBenchmark(("PinJointJacobians/" + m.name).c_str(), jointJacobians, &m);
    benchmark::RegisterBenchmark(("PinKinematicHessians/" + m.name).c_str(), hessians, &m, -1);
    const std::pair<int, const char*> frames[] = {{pinocchio::WORLD, "WORLD"},
                                                  {pinocchio::LOCAL, "LOCAL"},
                                                  {pinocchio::LOCAL_WORLD_ALIGNED,
                                                   "LOCAL_WORLD_ALIGNED"}};
    for (const auto& [rf, rf_name] : frames) {
      benchmark::RegisterBenchmark(("PinKinematicHessians/" + m.name + "/" + rf_name).c_str(),
                                   hessians, &m, rf);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
