// SPDX-License-Identifier: BSD-3-Clause
// Google Benchmark of the multi-loop mechanism analyses on the Stewart-Gough platform 6-UPS
// (36 joints, 32 bodies, 5 loops; built here as python/screwjet/mechanism_models.py builds
// it; the six legs are the inputs, the platform the output body):
//   ClosureDerivatives/order:3            computeClosureDerivatives on a preallocated
//                                         ClosureDerivativesData (no allocation)
//   ClosureDerivativesAllocating/order:3  the form that builds its workspace per call
//   NumericalClosure/7points              the peer: closeMechanism with the legs held at 7
//                                         points of the input path, 7-point differences
//   LocalMobility/order:3[/legs_locked]   localMobility, free and with the legs locked
// Every benchmark is registered once per round (/round:r) in this order, so the rounds
// alternate; at the end the medians over rounds and the median per-round ratio
// NumericalClosure / ClosureDerivatives are printed (CPU times: the machine may be shared).
//   bench_mechanism [--rounds=N] [google benchmark flags]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "screwjet/screwjet.hpp"

namespace {

using screwjet::Mechanism;
using Vec3 = Eigen::Vector3d;

struct StewartGough {
  Mechanism mech;
  std::vector<int> inputs;
  int output = 1;
};

// Joints added one at a time (as mechanism_models._Builder): body pairs and unit screws.
struct Builder {
  std::vector<std::pair<int, int>> joints;
  std::vector<Eigen::Matrix<double, 6, 1>> screws;
  int bodies = 1;  // the ground
  int body() { return bodies++; }
  int revolute(int a, int b, const Vec3& axis, const Vec3& point) {
    const Vec3 w = axis.normalized();
    Eigen::Matrix<double, 6, 1> s;
    s << w, point.cross(w);
    return add(a, b, s);
  }
  int prismatic(int a, int b, const Vec3& direction) {
    Eigen::Matrix<double, 6, 1> s;
    s << Vec3::Zero(), direction.normalized();
    return add(a, b, s);
  }
  void spherical(int a, int b, const Vec3 axes[3], const Vec3& point) {
    const int first = body(), second = body();
    revolute(a, first, axes[0], point);
    revolute(first, second, axes[1], point);
    revolute(second, b, axes[2], point);
  }
  int add(int a, int b, const Eigen::Matrix<double, 6, 1>& s) {
    joints.emplace_back(a, b);
    screws.push_back(s);
    return int(joints.size()) - 1;
  }
};

StewartGough stewartGough() {
  Builder b;
  const int platform = b.body();
  std::vector<int> legs;
  const double deg = M_PI / 180.0;
  for (int i = 0; i < 6; ++i) {
    const int pair = i / 2, side = i % 2;
    const double base_angle = (120.0 * pair + (side == 0 ? -12.0 : 12.0)) * deg;
    const double top_angle = (120.0 * pair + 60.0 + (side == 0 ? -50.0 : 50.0)) * deg;
    const Vec3 foot = 0.6 * Vec3(std::cos(base_angle), std::sin(base_angle), 0.0);
    const Vec3 top =
        Vec3(0.02, -0.01, 0.7) + 0.35 * Vec3(std::cos(top_angle), std::sin(top_angle), 0.0);
    const Vec3 leg = top - foot;
    const Vec3 d = leg.normalized();
    const Vec3 helper = std::abs(d(0)) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    const Vec3 e1 = d.cross(helper).normalized();
    const Vec3 axes[3] = {e1, d.cross(e1), d};
    const int cross = b.body(), lower = b.body(), upper = b.body();
    b.revolute(0, cross, e1, foot);
    b.revolute(cross, lower, axes[1], foot);
    legs.push_back(b.prismatic(lower, upper, leg));
    b.spherical(upper, platform, axes, top);
  }
  screwjet::Matrix6X<double> screws(6, Eigen::Index(b.screws.size()));
  for (std::size_t k = 0; k < b.screws.size(); ++k) screws.col(Eigen::Index(k)) = b.screws[k];
  return {Mechanism(b.joints, screws), legs, platform};
}

const StewartGough& model() {
  static const StewartGough m = stewartGough();
  return m;
}

// The inputs' q', q'', q''' (3 x 6), fixed values of the size of the Python benchmark's.
Eigen::MatrixXd inputDerivatives() {
  Eigen::MatrixXd d(3, 6);
  d << 0.03, -0.13, 0.06, 0.01, -0.05, 0.09, -0.07, 0.04, 0.11, -0.02, 0.08, -0.03, 0.05, 0.02,
      -0.09, 0.12, -0.04, 0.07;
  return d;
}

// q', q'', q''' of every joint by the Newton closure along q_in(t) at t = -3h..3h and
// 7-point central differences (bench_mechanism.py's numerical_closure_derivatives).
Eigen::MatrixXd numericalClosure(const StewartGough& m,
                                 const Eigen::VectorXd& q,
                                 const std::vector<bool>& held,
                                 const Eigen::MatrixXd& d,
                                 double h = 5e-3) {
  std::vector<Eigen::VectorXd> f;
  for (int k = -3; k <= 3; ++k) {
    const double t = k * h;
    Eigen::VectorXd guess = q;
    for (std::size_t i = 0; i < m.inputs.size(); ++i) {
      const Eigen::Index c = Eigen::Index(i);
      guess(m.inputs[i]) += d(0, c) * t + d(1, c) * t * t / 2 + d(2, c) * t * t * t / 6;
    }
    f.push_back(screwjet::closeMechanism(m.mech, guess, held, 1e-14, 100));
  }
  auto at = [&](int k) -> const Eigen::VectorXd& { return f[std::size_t(k + 3)]; };
  Eigen::MatrixXd out(3, q.size());
  out.row(0) = (-at(2) + 8 * at(1) - 8 * at(-1) + at(-2)) / (12 * h);
  out.row(1) = (-at(2) + 16 * at(1) - 30 * at(0) + 16 * at(-1) - at(-2)) / (12 * h * h);
  out.row(2) =
      (-at(3) + 8 * at(2) - 13 * at(1) + 13 * at(-1) - 8 * at(-2) + at(-3)) / (8 * h * h * h);
  return out;
}

void bmClosureDerivatives(benchmark::State& state) {
  const StewartGough& m = model();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mech.dof());
  const Eigen::MatrixXd d = inputDerivatives();
  screwjet::ClosureDerivativesData data(m.mech, m.inputs, 3, m.output);
  for (auto _ : state) {
    screwjet::computeClosureDerivatives(m.mech, data, q, d);
    benchmark::DoNotOptimize(data.joints.data());
    benchmark::ClobberMemory();
  }
}

void bmClosureDerivativesAllocating(benchmark::State& state) {
  const StewartGough& m = model();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mech.dof());
  const Eigen::MatrixXd d = inputDerivatives();
  for (auto _ : state) {
    const auto r = screwjet::computeClosureDerivatives(m.mech, q, m.inputs, d, m.output);
    benchmark::DoNotOptimize(r.joints.data());
  }
}

void bmNumericalClosure(benchmark::State& state) {
  const StewartGough& m = model();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mech.dof());
  const Eigen::MatrixXd d = inputDerivatives();
  std::vector<bool> held(std::size_t(m.mech.dof()), false);
  for (int j : m.inputs) held[std::size_t(j)] = true;
  for (auto _ : state) {
    const Eigen::MatrixXd r = numericalClosure(m, q, held, d);
    benchmark::DoNotOptimize(r.data());
  }
}

void bmLocalMobility(benchmark::State& state, bool legs_locked) {
  const StewartGough& m = model();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mech.dof());
  std::vector<bool> locked;
  if (legs_locked) {
    locked.assign(std::size_t(m.mech.dof()), false);
    for (int j : m.inputs) locked[std::size_t(j)] = true;
  }
  for (auto _ : state) {
    const auto r = screwjet::localMobility(m.mech, q, 3, 1e-8, 1e-9, locked);
    benchmark::DoNotOptimize(r.dof);
  }
}

// The console output, plus each benchmark's real time per round (the name without /round:r).
class RoundsReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration) continue;
      std::string name = r.benchmark_name();
      name = name.substr(0, name.find("/round:"));
      times[name].push_back(r.GetAdjustedCPUTime());  // CPU time (a shared machine), in us
    }
  }
  std::map<std::string, std::vector<double>> times;
};

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 ? v[k] : (v[k - 1] + v[k]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--rounds=", 0) == 0) {
      rounds = std::max(1, std::atoi(a.c_str() + 9));
    } else {
      args.push_back(argv[i]);
    }
  }
  // The values agree before anything is timed (1e-6: the differences' truncation).
  {
    const StewartGough& m = model();
    const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.mech.dof());
    std::vector<bool> held(std::size_t(m.mech.dof()), false);
    for (int j : m.inputs) held[std::size_t(j)] = true;
    const Eigen::MatrixXd d = inputDerivatives();
    const auto ours = screwjet::computeClosureDerivatives(m.mech, q, m.inputs, d, m.output);
    const double gap = (ours.joints - numericalClosure(m, q, held, d)).cwiseAbs().maxCoeff();
    std::printf(
        "Stewart-Gough 6-UPS: %d joints, %d bodies, %d loops; closure derivatives vs "
        "the differentiated numerical closure: max gap %.1e\n",
        m.mech.dof(), m.mech.bodyCount(), m.mech.loopCount(), gap);
    if (!(gap < 1e-6)) return 1;
  }
  for (int r = 0; r < rounds; ++r) {
    const std::string round = "/round:" + std::to_string(r);
    benchmark::RegisterBenchmark(("ClosureDerivatives/order:3" + round).c_str(),
                                 bmClosureDerivatives)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("ClosureDerivativesAllocating/order:3" + round).c_str(),
                                 bmClosureDerivativesAllocating)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("NumericalClosure/7points" + round).c_str(), bmNumericalClosure)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("LocalMobility/order:3" + round).c_str(), bmLocalMobility, false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("LocalMobility/order:3/legs_locked" + round).c_str(),
                                 bmLocalMobility, true)
        ->Unit(benchmark::kMicrosecond);
  }
  int count = int(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  RoundsReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::printf("\nmedians over %d alternating rounds (us per call):\n", rounds);
  for (const auto& [name, t] : reporter.times)
    std::printf("  %-40s %10.1f\n", name.c_str(), median(t));
  const auto& cd = reporter.times["ClosureDerivatives/order:3"];
  const auto& nc = reporter.times["NumericalClosure/7points"];
  std::vector<double> ratios;
  for (std::size_t k = 0; k < std::min(cd.size(), nc.size()); ++k) ratios.push_back(nc[k] / cd[k]);
  std::printf("  NumericalClosure / ClosureDerivatives (median per-round ratio): %.2f\n",
              median(ratios));
  return 0;
}
