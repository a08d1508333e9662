// SPDX-License-Identifier: BSD-3-Clause
// The batch component of the bindings: pooled workspaces and the runner of batch calls.
//
// Threading model. A bound call converts and checks its arguments and allocates its output
// arrays with the GIL held, then hands the computation to runBatch(owner, key, count,
// num_threads, units, work):
//  - work(w, b0, b1) computes configurations b0..b1-1 with the workspace w and writes only
//    the output rows of those configurations; it never touches a Python object;
//  - each participant leases a workspace of its own from the owner's pool (WorkspacePool),
//    so that concurrent calls on one chain or model never share one;
//  - a single-threaded call whose work is small (count * units <= kHoldGilBelow derivative
//    entries: a few microseconds) keeps the GIL and runs straight through;
//  - otherwise the GIL is released. One thread: the caller works alone. Several: the caller
//    and up to threads - 1 persistent workers of the process-wide pool (worker_pool.hpp; a
//    busy or oversubscribed pool falls back to threads started for the call) take chunks of
//    the batch in turn;
//  - every participant works in slices of about kSliceTarget and polls the call's stop flag
//    between them (and, through the kernels' CancelScope, within them); the caller also runs
//    Python's signal handlers, so that Ctrl-C stops every participant (interrupt.hpp);
//  - the first exception of any participant stops the others and is rethrown, with the GIL
//    held, once all have returned; the leased workspaces go back to the pool.
//
// Workspaces. Each kind of workspace is keyed by its own key type, the parameters it is built
// for (WorkspaceKey<W>: a Data by frame, order and target body; a DynamicsData by its
// time-derivative and mass-derivative orders; ...). A pool keeps at most kKeepPerKey idle
// workspaces per key, within the process-wide memory limit (pooledBytes()).
#pragma once

#include <pybind11/pybind11.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <vector>

#include "interrupt.hpp"
#include "screwjet/screwjet.hpp"
#include "worker_pool.hpp"

namespace screwjet::python {

namespace py = pybind11;

/// Process-wide cap on allocations that grow like n^order (workspaces and dense tensors).
std::size_t& memoryLimit();

/// Bytes held by idle pooled workspaces of all pools together (kept within memoryLimit()).
std::atomic<std::size_t>& pooledBytes();

/// A Data (joint screws and their partial derivatives up to `order`) for a frame and target
/// body (-1: the tip).
struct KinematicsKey {
  Frame frame;
  int order;
  int body;
  using Workspace = Data;
};
/// A TimeData (time derivatives up to `order`) for a frame and target body.
struct TimeKey {
  Frame frame;
  int order;
  int body;
  using Workspace = TimeData;
};
/// An FkData (pose derivatives up to `order`) for a target body.
struct PoseDerivativeKey {
  int order;
  int body;
  using Workspace = FkData;
};
/// A DynamicsData with time derivatives of tau up to `time_order` (0: the motion equations)
/// and mass-matrix derivatives up to `derivative_order` (0: none).
struct DynamicsKey {
  int time_order;
  int derivative_order;
  using Workspace = DynamicsData;
};

/// The workspaces of the second-order inverse-dynamics derivatives, leased together: the
/// DynamicsData of the Newton-Euler pass and the second-order one (about 5 n^3 doubles).
struct DynamicsSecondOrderData {
  DynamicsData first;
  InverseDynamicsSecondDerivativesData second;
  DynamicsSecondOrderData(const Tree& tree, std::size_t memory_limit)
      : first(tree, 0, 0, memory_limit), second(tree) {}
};
/// A DynamicsSecondOrderData for a model's tree (a pool serves one model: one tree).
struct DynamicsSecondOrderKey {
  const Tree* tree;
  using Workspace = DynamicsSecondOrderData;
};

inline bool operator<(const KinematicsKey& a, const KinematicsKey& b) {
  return std::tie(a.frame, a.order, a.body) < std::tie(b.frame, b.order, b.body);
}
inline bool operator<(const TimeKey& a, const TimeKey& b) {
  return std::tie(a.frame, a.order, a.body) < std::tie(b.frame, b.order, b.body);
}
inline bool operator<(const PoseDerivativeKey& a, const PoseDerivativeKey& b) {
  return std::tie(a.order, a.body) < std::tie(b.order, b.body);
}
inline bool operator<(const DynamicsKey& a, const DynamicsKey& b) {
  return std::tie(a.time_order, a.derivative_order) < std::tie(b.time_order, b.derivative_order);
}
inline bool operator<(const DynamicsSecondOrderKey& a, const DynamicsSecondOrderKey& b) {
  return std::less<const Tree*>()(a.tree, b.tree);
}

/// The key type of workspace W.
template <typename W>
struct WorkspaceKeyOf;
template <>
struct WorkspaceKeyOf<Data> {
  using type = KinematicsKey;
};
template <>
struct WorkspaceKeyOf<TimeData> {
  using type = TimeKey;
};
template <>
struct WorkspaceKeyOf<FkData> {
  using type = PoseDerivativeKey;
};
template <>
struct WorkspaceKeyOf<DynamicsData> {
  using type = DynamicsKey;
};
template <>
struct WorkspaceKeyOf<DynamicsSecondOrderData> {
  using type = DynamicsSecondOrderKey;
};
template <typename W>
using WorkspaceKey = typename WorkspaceKeyOf<W>::type;

/// A new workspace for a key (size-checked against the memory limit by its constructor).
std::unique_ptr<Data> makeWorkspace(const Chain& chain, const KinematicsKey& key);
std::unique_ptr<TimeData> makeWorkspace(const Chain& chain, const TimeKey& key);
std::unique_ptr<FkData> makeWorkspace(const Chain& chain, const PoseDerivativeKey& key);
std::unique_ptr<DynamicsData> makeWorkspace(const Chain& chain, const DynamicsKey& key);
std::unique_ptr<DynamicsSecondOrderData> makeWorkspace(const Chain& chain,
                                                       const DynamicsSecondOrderKey& key);

/// Bytes a pooled workspace holds, for the pools' budget.
std::size_t workspaceBytes(const Data& w);
std::size_t workspaceBytes(const TimeData& w);
std::size_t workspaceBytes(const FkData& w);
std::size_t workspaceBytes(const DynamicsData& w);
std::size_t workspaceBytes(const DynamicsSecondOrderData& w);

/// Idle workspaces of one chain (or model), of every kind, by key. A call leases one per
/// participant (acquire) and the lease gives it back when it ends.
class WorkspacePool {
 public:
  WorkspacePool() = default;
  WorkspacePool(const WorkspacePool&) = delete;
  WorkspacePool& operator=(const WorkspacePool&) = delete;
  ~WorkspacePool();  // gives the idle workspaces' bytes back to the process-wide budget

  template <typename W>
  class Lease {
   public:
    Lease(const WorkspacePool& pool, WorkspaceKey<W> key, std::unique_ptr<W> w, std::size_t bytes)
        : pool_(&pool), key_(key), w_(std::move(w)), bytes_(bytes) {}
    Lease(Lease&&) noexcept = default;
    Lease& operator=(Lease&&) noexcept = default;
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    ~Lease() {
      if (w_) pool_->release(key_, std::move(w_), bytes_);
    }
    W& operator*() const { return *w_; }
    W* operator->() const { return w_.get(); }

   private:
    const WorkspacePool* pool_;
    WorkspaceKey<W> key_;
    std::unique_ptr<W> w_;
    std::size_t bytes_;  // workspaceBytes(*w_), computed once when it was built
  };

  /// A workspace for `key`, idle in the pool or newly built for `chain` (call with the GIL
  /// held; a build can raise KeyboardInterrupt).
  template <typename Key, typename W = typename Key::Workspace>
  Lease<W> acquire(const Chain& chain, const Key& key) const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& free = list<W>()[key];
      if (!free.empty()) {
        Idle<W> idle = std::move(free.back());
        free.pop_back();
        pooledBytes() -= idle.bytes;
        return Lease<W>(*this, key, std::move(idle.w), idle.bytes);
      }
    }
    // A new workspace may be hundreds of MB, cleared in pieces that poll the CancelScope: built
    // without the GIL and interruptible, so that Ctrl-C stops it (KeyboardInterrupt).
    std::unique_ptr<W> w;
    runInterruptible([&] { w = makeWorkspace(chain, key); });
    const std::size_t bytes = workspaceBytes(*w);
    return Lease<W>(*this, key, std::move(w), bytes);
  }

 private:
  static constexpr std::size_t kKeepPerKey = 8;  // enough for the threads of a batch call

  template <typename W>
  void release(const WorkspaceKey<W>& key, std::unique_ptr<W> w, std::size_t bytes) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& free = list<W>()[key];
    if (free.size() < kKeepPerKey && pooledBytes().fetch_add(bytes) + bytes <= memoryLimit()) {
      free.push_back(Idle<W>{std::move(w), bytes});
    } else if (free.size() < kKeepPerKey) {
      pooledBytes() -= bytes;  // over the process-wide budget: drop it
    }
  }

  template <typename W>
  struct Idle {
    std::unique_ptr<W> w;
    std::size_t bytes;
  };
  template <typename W>
  using FreeList = std::map<WorkspaceKey<W>, std::vector<Idle<W>>>;
  template <typename W>
  FreeList<W>& list() const {
    return std::get<FreeList<W>>(free_);
  }

  mutable std::mutex mutex_;
  mutable std::tuple<FreeList<Data>,
                     FreeList<TimeData>,
                     FreeList<FkData>,
                     FreeList<DynamicsData>,
                     FreeList<DynamicsSecondOrderData>>
      free_;
};

/// Worker threads a batch of `count` configurations uses with num_threads requested.
inline int batchThreads(py::ssize_t count, int num_threads) {
  return int(std::min<py::ssize_t>(std::max(1, num_threads), std::max<py::ssize_t>(count, 1)));
}

/// Below this many derivative entries (units times configurations) a single-threaded call
/// keeps the GIL: the work takes a few microseconds, less than other threads would gain.
constexpr long double kHoldGilBelow = 2048;

/// Work between two polls of one batch participant: long enough that a poll (a clock read and
/// an atomic load) costs nothing, short enough that a stop reaches every participant at once.
constexpr auto kSliceTarget = std::chrono::microseconds(500);

/// One participant of a batch call: its interrupt poll and the slice size it has learnt.
struct BatchParticipant {
  InterruptPoll poll;
  py::ssize_t slice = 1;
};

/// Runs work(w, b, e) over [b0, b1) in slices timed to about kSliceTarget (doubling from one
/// configuration), polling between slices and, through the kernels' CancelScope, within them.
/// Throws WorkStopped once the call is stopped.
template <typename W, typename Work>
void runSliced(Work& work, W& w, py::ssize_t b0, py::ssize_t b1, BatchParticipant& p) {
  using Clock = InterruptPoll::Clock;
  constexpr py::ssize_t kMaxSlice = py::ssize_t(1) << 40;
  const CancelScope scope(&InterruptPoll::kernelPoll, &p.poll);
  auto start = Clock::now();
  while (b0 < b1) {
    const py::ssize_t end = b0 + std::min(p.slice, b1 - b0);
    work(w, b0, end);
    b0 = end;
    const auto now = Clock::now();
    if (now - start < kSliceTarget / 2) {
      p.slice = std::min(kMaxSlice, p.slice * 2);
    } else if (now - start > kSliceTarget * 2) {
      p.slice = std::max<py::ssize_t>(1, p.slice / 2);
    }
    start = now;
    p.poll(now);
  }
}

/// Runs work(workspace, begin, end) over the `count` configurations [0, count) on up to
/// num_threads participants (see the threading model above). `owner` is what the workspaces
/// belong to: anything with chain() and workspaces() (a PyChain, a dynamic model); `key`
/// says which workspace (and so its type); `units` is the work of one configuration in
/// derivative entries (about the 6-vectors it computes), for the decision to keep the GIL.
template <typename Owner, typename Key, typename Work>
void runBatch(const Owner& owner,
              const Key& key,
              py::ssize_t count,
              int num_threads,
              long double units,
              Work&& work) {
  using W = typename Key::Workspace;
  using Lease = WorkspacePool::Lease<W>;
  const WorkspacePool& pool = owner.workspaces();
  const int threads = batchThreads(count, num_threads);
  if (threads == 1) {  // the common single call: no thread, no lease vector
    const Lease lease = pool.acquire(owner.chain(), key);
    // Releasing and retaking the GIL costs about 0.1 us: keep it for work of a few us.
    if (units * (long double)count <= kHoldGilBelow) {
      work(*lease, py::ssize_t(0), count);
      return;
    }
    StopFlag stop;
    BatchParticipant caller{InterruptPoll(stop, true)};
    {
      py::gil_scoped_release release;
      try {
        runSliced(work, *lease, py::ssize_t(0), count, caller);
      } catch (const WorkStopped&) {
        // caller.poll.error() says why
      }
    }
    if (caller.poll.error()) std::rethrow_exception(caller.poll.error());
    return;
  }
  std::vector<Lease> leases;
  leases.reserve(std::size_t(threads));
  for (int t = 0; t < threads; ++t) leases.push_back(pool.acquire(owner.chain(), key));
  StopFlag stop;
  std::vector<BatchParticipant> participants;
  participants.reserve(std::size_t(threads));
  for (int t = 0; t < threads; ++t) participants.push_back({InterruptPoll(stop, t == 0)});
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  {
    py::gil_scoped_release release;
    // Participant t works with leases[t]; its first exception stops the others.
    auto participate = [&](int t, py::ssize_t b0, py::ssize_t b1) {
      const auto i = std::size_t(t);
      try {
        runSliced(work, *leases[i], b0, b1, participants[i]);
      } catch (const WorkStopped&) {
        // stopped by another participant or by a signal handler
      } catch (...) {
        if (!errors[i]) errors[i] = std::current_exception();
        stop.raise();
      }
    };
    struct Context {
      decltype(participate)* body;
      InterruptPoll* caller;
    } context{&participate, &participants[0].poll};
    BatchJob job{[](void* ctx, int t, std::int64_t b0, std::int64_t b1) {
                   (*static_cast<Context*>(ctx)->body)(t, py::ssize_t(b0), py::ssize_t(b1));
                 },
                 &context, std::int64_t(count), threads};
    job.stop = stop.atomic();
    job.waiting = [](void* ctx) {
      static_cast<Context*>(ctx)->caller->checkSignals(InterruptPoll::Clock::now());
    };
    // Pool busy or oversubscribed: threads of this call.
    if (!runOnPool(job)) runOnThreads(job);
  }
  if (participants[0].poll.error()) std::rethrow_exception(participants[0].poll.error());
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace screwjet::python
