// SPDX-License-Identifier: BSD-3-Clause
// Shared binding machinery: frame names, numpy input checks, the per-chain workspace pool and
// the batch runner that releases the GIL.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "screwjet/screwjet.hpp"

namespace screwjet::python {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// Process-wide cap on allocations that grow like n^order (workspaces and dense tensors).
std::size_t& memoryLimit();

/// Parses "spatial" | "body" | "hybrid", the Pinocchio names "world" | "local" |
/// "local_world_aligned" (any case), or a screwjet.Frame member.
Frame parseFrame(const py::handle& frame);

/// Converts any array-like to a C-contiguous float64 array; raises ValueError (not a numpy
/// TypeError) for objects that are not numeric.
Array asArray(const py::handle& obj, const char* name);

/// "(6, 7)"-style text of an array's shape, for error messages.
std::string shapeOf(const py::array& a);

/// Throws ValueError unless every entry is finite.
void requireFinite(const Array& a, const char* name);

/// Joint configurations: q of shape (n,) or a batch (B, n). batch = -1 for a single q.
struct Configurations {
  Array array;
  py::ssize_t batch = -1;
  const double* row(py::ssize_t b) const { return array.data() + b * array.shape(array.ndim() - 1); }
  py::ssize_t count() const { return batch < 0 ? 1 : batch; }
};
Configurations asConfigurations(const py::handle& q, int n, const char* name = "q");

/// body argument: None -> -1 (the tip), else 0 <= body < n.
int parseBody(const py::handle& body, int n);

int checkThreads(int num_threads);

/// Raises ValueError before anything is allocated when the workspace of (active joints,
/// order, frame) plus `output_bytes` would exceed the memory limit.
void checkWorkspace(int active, int order, Frame frame, long double output_bytes);

/// The immutable chain plus a pool of workspaces keyed by (frame, order, body): a call takes
/// a Data from the pool (or builds one), uses it with the GIL released, and returns it, so
/// concurrent calls on one chain never share a Data.
class PyChain {
 public:
  explicit PyChain(Chain chain) : chain_(std::move(chain)), pool_(std::make_unique<Pool>()) {}
  const Chain& chain() const { return chain_; }

  class Lease {
   public:
    Lease(const PyChain& owner, std::tuple<int, int, int> key, std::unique_ptr<Data> data)
        : owner_(&owner), key_(key), data_(std::move(data)) {}
    Lease(Lease&&) = default;
    Lease& operator=(Lease&&) = default;
    Lease(const Lease&) = delete;
    ~Lease() {
      if (data_) owner_->release(key_, std::move(data_));
    }
    Data& operator*() const { return *data_; }
    Data* operator->() const { return data_.get(); }

   private:
    const PyChain* owner_;
    std::tuple<int, int, int> key_;
    std::unique_ptr<Data> data_;
  };

  /// A workspace for (frame, max_order, body); builds one (size-checked) if none is free.
  Lease acquire(Frame frame, int max_order, int body) const;

 private:
  void release(const std::tuple<int, int, int>& key, std::unique_ptr<Data> data) const;

  struct Pool {
    std::mutex mutex;
    std::map<std::tuple<int, int, int>, std::vector<std::unique_ptr<Data>>> free;
    std::size_t bytes = 0;  // kept within memoryLimit()
  };
  Chain chain_;
  std::unique_ptr<Pool> pool_;  // behind a pointer so that PyChain stays movable
};

/// Runs work(data, begin, end) over [0, count) on num_threads threads with the GIL released,
/// each thread with its own workspace; rethrows the first worker exception afterwards.
template <typename Work>
void runBatch(const PyChain& chain, Frame frame, int order, int body, py::ssize_t count,
              int num_threads, Work&& work) {
  const int threads = int(std::min<py::ssize_t>(std::max(1, num_threads), std::max<py::ssize_t>(count, 1)));
  std::vector<PyChain::Lease> leases;
  leases.reserve(std::size_t(threads));
  for (int t = 0; t < threads; ++t) leases.push_back(chain.acquire(frame, order, body));
  py::gil_scoped_release release;
  if (threads == 1) {
    work(*leases[0], py::ssize_t(0), count);
    return;
  }
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  pool.reserve(std::size_t(threads));
  for (int t = 0; t < threads; ++t) {
    const py::ssize_t begin = count * t / threads, end = count * (t + 1) / threads;
    pool.emplace_back([&, t, begin, end] {
      try {
        work(*leases[std::size_t(t)], begin, end);
      } catch (...) {
        errors[std::size_t(t)] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

/// A new float64 array of the given shape; strides default to C order.
inline py::array_t<double> newArray(std::vector<py::ssize_t> shape,
                                    std::vector<py::ssize_t> strides = {}) {
  if (strides.empty()) return py::array_t<double>(shape);
  return py::array_t<double>(shape, strides);
}

/// Writes a 4x4 pose into a C-ordered 16-double buffer.
inline void storePose(const SE3& T, double* out) {
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> pose(out);
  pose = T.homogeneous();
}

void exposeCore(py::module_& m);
void exposeChain(py::module_& m);
void exposeKinematics(py::module_& m);
void exposeDerivatives(py::module_& m);

}  // namespace screwjet::python
