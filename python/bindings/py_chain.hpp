// SPDX-License-Identifier: BSD-3-Clause
// The bound Chain: the immutable chain, how it was built (for pickling), its pool of
// workspaces (batch.hpp) and its cache of dense exporters.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "batch.hpp"

namespace screwjet::python {

/// Dense exporters (algorithm/dense.hpp) of one chain's joint-screw blocks by (frame, order,
/// body), built on first use and shared read-only by later calls, threads and results.
class DenseExporterCache {
 public:
  explicit DenseExporterCache(int dof) : dof_(dof) {}

  /// The exporter of the order-`order` block for (frame, body). Its gather table is kept
  /// only when small (16 MB, and an eighth of the memory limit): above, the export is bound
  /// by memory traffic anyway and the exporter enumerates the entries instead.
  std::shared_ptr<const DenseExporter> get(Frame frame, int order, int body);

 private:
  struct Key {
    Frame frame;
    int order;
    int body;
    bool operator<(const Key& o) const {
      return std::tie(frame, order, body) < std::tie(o.frame, o.order, o.body);
    }
  };
  int dof_;
  std::mutex mutex_;
  std::map<Key, std::shared_ptr<const DenseExporter>> exporters_;
};

struct ChainRecipe;  // chain_state.hpp

/// The chain plus its workspace pool: a call leases workspaces (runBatch), uses them with the
/// GIL released, and gives them back, so concurrent calls on one chain never share one.
class PyChain {
 public:
  explicit PyChain(Chain chain, std::shared_ptr<const ChainRecipe> recipe = nullptr)
      : chain_(std::move(chain)),
        recipe_(std::move(recipe)),
        workspaces_(std::make_unique<WorkspacePool>()),
        dense_exporters_(std::make_shared<DenseExporterCache>(chain_.dof())) {}
  const Chain& chain() const { return chain_; }
  /// How the chain was built, for its pickled state (nullptr: from its body description).
  const std::shared_ptr<const ChainRecipe>& recipe() const { return recipe_; }
  /// The idle workspaces of this chain (runBatch leases from it).
  const WorkspacePool& workspaces() const { return *workspaces_; }
  /// The chain's dense exporters (shared, so that results exporting later can keep them).
  const std::shared_ptr<DenseExporterCache>& denseExporters() const { return dense_exporters_; }

 private:
  Chain chain_;
  std::shared_ptr<const ChainRecipe> recipe_;
  std::unique_ptr<WorkspacePool> workspaces_;  // behind a pointer so that PyChain stays movable
  std::shared_ptr<DenseExporterCache> dense_exporters_;
};

}  // namespace screwjet::python
