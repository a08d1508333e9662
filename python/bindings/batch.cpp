// SPDX-License-Identifier: BSD-3-Clause
// The workspaces of the batch component (see batch.hpp): how each kind is built from its key,
// what it weighs, and the process-wide budgets.
#include "batch.hpp"

namespace screwjet::python {

std::atomic<std::size_t>& pooledBytes() {
  static std::atomic<std::size_t> bytes{0};
  return bytes;
}

std::size_t& memoryLimit() {
  static std::size_t limit = kDefaultMemoryLimit;
  return limit;
}

std::unique_ptr<Data> makeWorkspace(const Chain& chain, const KinematicsKey& key) {
  return std::make_unique<Data>(chain, key.order, key.frame, key.body, memoryLimit());
}

std::unique_ptr<TimeData> makeWorkspace(const Chain& chain, const TimeKey& key) {
  return std::make_unique<TimeData>(chain, key.order, key.frame, key.body);
}

std::unique_ptr<FkData> makeWorkspace(const Chain& chain, const PoseDerivativeKey& key) {
  return std::make_unique<FkData>(chain, key.order, key.body, memoryLimit());
}

std::unique_ptr<DynamicsData> makeWorkspace(const Chain& chain, const DynamicsKey& key) {
  return std::make_unique<DynamicsData>(chain, key.time_order, key.derivative_order, memoryLimit());
}

std::unique_ptr<DynamicsSecondOrderData> makeWorkspace(const Chain&,
                                                       const DynamicsSecondOrderKey& key) {
  return std::make_unique<DynamicsSecondOrderData>(*key.tree, memoryLimit());
}

std::size_t workspaceBytes(const Data& w) {
  return Data::estimateBytes(w.active_joints, w.max_order, w.frame);
}

std::size_t workspaceBytes(const TimeData& w) {
  return std::size_t(w.dof()) * std::size_t(w.max_order + 1) * 3 * 6 * sizeof(double);
}

std::size_t workspaceBytes(const DynamicsData& w) {
  const std::size_t n = std::size_t(w.dof());
  std::size_t bytes = (n * 3 * 36 + n * 12 * 6 + 5 * n * n) * sizeof(double);
  bytes += std::size_t(w.max_order + 2) * (2 * 6 * n + 6 * n + 3 * 36) * sizeof(double);
  for (const auto& b : w.bodies)
    bytes += Data::estimateBytes(b.active_joints, b.max_order, b.frame);
  for (const auto& m : w.mass_derivatives) bytes += std::size_t(m.size()) * sizeof(double);
  for (const auto& m : w.weighted) bytes += std::size_t(m.size()) * sizeof(double);
  return bytes;
}

std::size_t workspaceBytes(const DynamicsSecondOrderData& w) {
  const std::size_t n = std::size_t(w.second.dof());
  // the four (n n, n) results, 8 (6, n) and 2 (6, n n) blocks
  return workspaceBytes(w.first) + (4 * n * n * n + 8 * 6 * n + 2 * 6 * n * n) * sizeof(double);
}

std::size_t workspaceBytes(const FkData& w) {
  std::size_t bytes = 0;
  for (const auto& b : w.blocks) bytes += std::size_t(b.size()) * sizeof(double);
  return bytes;
}

WorkspacePool::~WorkspacePool() {
  std::apply(
      [](auto&... lists) {
        auto drop = [](auto& list) {
          for (auto& entry : list)
            for (auto& idle : entry.second) pooledBytes() -= idle.bytes;
        };
        (drop(lists), ...);
      },
      free_);
}

}  // namespace screwjet::python
