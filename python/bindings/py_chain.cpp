// SPDX-License-Identifier: BSD-3-Clause
// The dense exporters a chain keeps (see py_chain.hpp).
#include "py_chain.hpp"

namespace screwjet::python {

std::shared_ptr<const DenseExporter> DenseExporterCache::get(Frame frame, int order, int body) {
  constexpr long double kMaxTableBytes = 16.0L * 1024 * 1024;
  constexpr std::size_t kMaxExporters = 16;  // per chain: frames x orders x bodies in use
  const int active = body < 0 ? dof_ : body + 1;
  const CompactPattern pattern = CompactPattern::screwEntries(frame, active, dof_, order);
  const long double table_limit = std::min(kMaxTableBytes, (long double)memoryLimit() / 8);
  const auto enumerating = [&] { return std::make_shared<const DenseExporter>(pattern, -1.0L); };
  if (DenseLayout::estimateBytes(pattern.sliceScalars()) > table_limit) return enumerating();
  const Key key{frame, order, body};
  std::lock_guard<std::mutex> lock(mutex_);
  auto found = exporters_.find(key);
  if (found != exporters_.end()) return found->second;
  if (exporters_.size() >= kMaxExporters) return enumerating();
  auto exporter = std::make_shared<const DenseExporter>(pattern, table_limit);
  exporters_.emplace(key, exporter);
  return exporter;
}

}  // namespace screwjet::python
