// SPDX-License-Identifier: BSD-3-Clause
// screw_derivatives (compact values + index), its dense export, jacobian_derivative.
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

#include "common.hpp"
#include "counts.hpp"
#include "dense_export.hpp"
#include "lifecycle.hpp"
#include "tree_calls.hpp"

namespace screwjet::python {

namespace {

constexpr const char* kCompactForm = "screw_derivatives(...).values with .index";

// The derivatives up to `order` of every configuration of q (GIL released, worker threads),
// each handed to sink(data, b) while its workspace holds them.
// `entries` is the column count of the order-`order` block (the work of one configuration).
// joints: q holds a tree's configurations and c is the path chain of a target, path joint k
// at tree joint joints[k] (gathered per configuration); nullptr: q is the chain's own.
template <typename Sink>
void derivativesOfBatch(const PyChain& c,
                        const Configurations& q,
                        const std::vector<int>* joints,
                        Frame frame,
                        int order,
                        int body,
                        std::int64_t entries,
                        int num_threads,
                        Sink&& sink) {
  const int n = c.chain().dof();
  runBatch(c, KinematicsKey{frame, order, body}, q.count(), num_threads, (long double)entries,
           [&](Data& d, py::ssize_t b0, py::ssize_t b1) {
             Eigen::VectorXd q_path(joints ? n : 0);  // a tree target's, once per slice
             for (py::ssize_t b = b0; b < b1; ++b) {
               const double* row = q.row(b);
               if (joints) {
                 for (int k = 0; k < n; ++k) q_path(k) = row[(*joints)[std::size_t(k)]];
                 row = q_path.data();
               }
               computeScrewDerivatives(c.chain(), d, Eigen::Map<const Eigen::VectorXd>(row, n),
                                       order);
               sink(d, b);
             }
           });
}

// Builds an index table; one of over 2^16 rows (milliseconds to seconds) without the GIL and
// interruptible (Ctrl-C).
template <typename F>
void buildIndexTable(std::int64_t rows, F&& build) {
  if (rows > (std::int64_t(1) << 16)) {
    runInterruptible(build);
  } else {
    build();
  }
}

/// The order-v derivatives of one call: values (6, m) or (B, 6, m) and their index rows.
struct ScrewDerivatives {
  py::array_t<double> values;
  int order;
  int dof;
  int active;
  int body;
  Frame frame;
  py::ssize_t batch;
  std::int64_t entries;  // m, the columns of values, counted once
  std::shared_ptr<DenseExporterCache> exporters;
  py::object index_cache = py::none();
  /// A tree target's: the tree joint of each path joint (index and dense() in tree numbers,
  /// dof the tree's); nullptr on a chain.
  std::shared_ptr<const std::vector<int>> tree_joints;

  py::array_t<std::int64_t> index() {
    if (index_cache.is_none()) {
      DerivativeIndex idx;
      buildIndexTable(entries, [&] {
        idx = derivativeIndex(frame, active, order);
        if (tree_joints) renameDerivativeIndex(idx, *tree_joints);
      });
      py::array_t<std::int64_t> out =
          emptyIndexArray({py::ssize_t(idx.rows()), py::ssize_t(idx.cols())});
      std::copy(idx.data(), idx.data() + idx.size(), out.mutable_data());
      makeReadOnly(out);
      index_cache = out;
    }
    return py::reinterpret_borrow<py::array_t<std::int64_t>>(index_cache);
  }

  py::array_t<double> dense(const hints::OptionalInt& max_bytes) const {
    if (tree_joints) return treeDense(max_bytes);
    const auto exporter = exporters->get(frame, order, body);
    return denseArray(DenseRequest{batch, {6}, exporter->pattern(), kCompactForm}, *exporter,
                      values, max_bytes);
  }

  // A tree target: the path's entries placed at their tree joint numbers (writeTreeDense).
  py::array_t<double> treeDense(const hints::OptionalInt& max_bytes) const {
    const CompactPattern pattern = CompactPattern::screwEntries(frame, active, dof, order);
    const std::size_t limit = parseMaxBytes(max_bytes);
    py::array_t<double> out =
        emptyArray(denseShape(DenseRequest{batch, {6}, pattern, kCompactForm}, limit), limit);
    const std::size_t per = denseScalarCount(dof, order);
    const double* src = values.data();
    double* dst = out.mutable_data();
    const py::ssize_t count = batch >= 0 ? batch : 1;
    runInterruptible([&] {
      for (py::ssize_t b = 0; b < count; ++b) {
        const Eigen::Map<const Block6<double>> block(src + 6 * entries * b, 6, entries);
        writeTreeDense(block, frame, *tree_joints, dof, order, dst + per * std::size_t(b));
      }
    });
    return out;
  }
};

py::tuple screwDerivativesState(const ScrewDerivatives& d) {
  const py::object body = d.body < 0 ? py::object(py::none()) : py::object(py::int_(d.body));
  py::tuple state = py::make_tuple(1, d.values, d.order, frameName(d.frame), d.dof, body);
  if (!d.tree_joints) return state;
  py::tuple joints(d.tree_joints->size());
  for (std::size_t k = 0; k < d.tree_joints->size(); ++k) joints[k] = py::int_((*d.tree_joints)[k]);
  return py::make_tuple(state[0], state[1], state[2], state[3], state[4], state[5], joints);
}

// A tree target's path joints in a pickled state: increasing tree joints in 0..dof-1, ending
// at the target's body.
std::shared_ptr<const std::vector<int>> stateTreeJoints(const py::handle& obj, int dof, int body) {
  if (!py::isinstance<py::tuple>(obj) || py::len(obj) == 0) {
    throw py::value_error("tree_joints: expected a non-empty tuple of joint numbers");
  }
  auto joints = std::make_shared<std::vector<int>>();
  const py::tuple items(py::reinterpret_borrow<py::object>(obj));
  for (std::size_t k = 0; k < items.size(); ++k) {
    joints->push_back(stateInt(items, k, "tree_joints", 0, dof - 1));
    if (k > 0 && (*joints)[k] <= (*joints)[k - 1]) {
      throw py::value_error("tree_joints: expected increasing joint numbers");
    }
  }
  if (joints->back() != body) throw py::value_error("tree_joints: must end at the target body");
  return joints;
}

ScrewDerivatives screwDerivativesFromState(const py::handle& state) {
  return rebuildFromState("ScrewDerivatives", [&] {
    // 7 items: a tree target's (its path joints last).
    const bool tree = py::isinstance<py::tuple>(state) && py::len(state) == 7;
    const py::tuple t = checkedState(state, tree ? 7 : 6);
    const int order = parseOrder(t[2], 1, kMaxOrder);
    const Frame frame = parseFrame(t[3]);
    const int dof = stateInt(t, 4, "dof", 1, std::numeric_limits<int>::max());
    const int body = t[5].is_none() ? -1 : stateInt(t, 5, "body", 0, dof - 1);
    const auto joints = tree ? stateTreeJoints(t[6], dof, body) : nullptr;
    const int active = joints ? int(joints->size()) : body < 0 ? dof : body + 1;
    const std::int64_t m = compactEntryCount(active, order, frame);
    auto [values, batch] = stateArray(t[1], {6, py::ssize_t(m)}, "values");
    ScrewDerivatives d{values, order, dof,
                       active, body,  frame,
                       batch,  m,     std::make_shared<DenseExporterCache>(dof)};
    d.tree_joints = joints;
    return d;
  });
}

// screw_derivatives of a chain (arguments parsed): the bound function's chain form, which a
// tree target's path chain runs too (q the tree's, joints the path's tree joints).
ScrewDerivatives chainScrewDerivatives(const PyChain& c,
                                       const Configurations& q,
                                       const std::vector<int>* joints,
                                       int order,
                                       Frame frame,
                                       int body,
                                       int num_threads) {
  const int n = c.chain().dof();
  const int active = body < 0 ? n : body + 1;
  // Size check first, in long double: 6 * entries may not fit in an int64 before it.
  checkWorkspace(active, order, frame,
                 approximateEntryCount(active, order, frame) * 6 * 8
                     * (long double)std::max<py::ssize_t>(q.count(), 1),
                 batchThreads(q.count(), num_threads));
  const std::int64_t mcols = compactEntryCount(active, order, frame);
  const py::ssize_t m6 = 6 * py::ssize_t(mcols);
  // C order: the component-major blocks are copied whole.
  std::vector<py::ssize_t> shape{6, py::ssize_t(mcols)};
  if (q.batch >= 0) shape.insert(shape.begin(), q.batch);
  py::array_t<double> values = emptyArray(shape);
  double* o = values.mutable_data();
  derivativesOfBatch(c, q, joints, frame, order, body, mcols, num_threads,
                     [&](const Data& d, py::ssize_t b) {
                       const double* block = d.derivatives[std::size_t(order)].data();
                       copyPolled(block, block + m6, o + m6 * b);
                     });
  requireFiniteResult(values, "screw_derivatives", {q.array});
  makeReadOnly(values);
  return ScrewDerivatives{
      values, order, n, active, body, frame, q.batch, mcols, c.denseExporters()};
}

// The path of each target of a derivative call; a frame on the ground has none (ValueError).
const std::vector<std::shared_ptr<const TreePathEntry>>& derivativePaths(
    const TreeTargets& targets) {
  for (const auto& path : targets.paths) {
    if (!path) {
      throw py::value_error(
          "body: the target is a frame fixed on the ground; no joint moves "
          "it, so all its derivatives are zero");
    }
  }
  return targets.paths;
}

// A path's bound chain (built by PyTree::path as a screwjet.Chain).
const PyChain& pathChain(const TreePathEntry& path) { return path.chain.cast<const PyChain&>(); }

// screw_derivatives of tree targets: the path chain's (its C++ form, no Python call between),
// its index and dense() in tree numbers.
py::object treeScrewDerivatives(const PyTree& tree,
                                const hints::ArrayLike& q_obj,
                                const hints::Int& order_arg,
                                const hints::FrameLike& frame_obj,
                                const py::object& body,
                                const hints::Int& threads_arg) {
  const TreeTargets targets = treeTargets(tree, body);
  const Configurations q = treeConfigurations(q_obj, tree.tree().dof());
  const auto& paths = derivativePaths(targets);
  const int order = parseOrder(order_arg, 1, kMaxOrder);
  const Frame frame = parseFrame(frame_obj);
  const int num_threads = parseThreads(threads_arg);
  py::list results;
  for (std::size_t t = 0; t < paths.size(); ++t) {
    ScrewDerivatives d = chainScrewDerivatives(pathChain(*paths[t]), q, &paths[t]->joints, order,
                                               frame, -1, num_threads);
    d.dof = tree.tree().dof();
    d.body = targets.targets[t].body;
    d.tree_joints = std::shared_ptr<const std::vector<int>>(paths[t], &paths[t]->joints);
    results.append(py::cast(std::move(d)));
  }
  return targets.several ? py::object(results) : py::object(results[0]);
}

// jacobian_derivative of tree targets: each path chain's order-v block written straight into
// its target's slice of one (T?, B?, 6, n, ..., n) result in tree joint numbers (writeTreeDense,
// which clears the slice and places the path's entries), without a compact result between.
py::object treeJacobianDerivative(const PyTree& tree,
                                  const hints::ArrayLike& q_obj,
                                  const hints::Int& order_arg,
                                  const hints::FrameLike& frame_obj,
                                  const py::object& body,
                                  const hints::OptionalInt& max_bytes,
                                  const hints::Int& threads_arg,
                                  const py::object& out_obj) {
  const TreeTargets targets = treeTargets(tree, body);
  const int n = tree.tree().dof();
  const Configurations q = treeConfigurations(q_obj, n);
  const auto& paths = derivativePaths(targets);
  const int order = parseOrder(order_arg, 1, kMaxOrder);
  const Frame frame = parseFrame(frame_obj);
  const int num_threads = parseThreads(threads_arg);
  const std::size_t limit =
      out_obj.is_none() ? parseMaxBytes(max_bytes) : std::numeric_limits<std::size_t>::max();
  // Each target's dense size first (the message points to the compact form), then the whole.
  std::vector<py::ssize_t> shape;
  for (const auto& path : paths) {
    const CompactPattern pattern =
        CompactPattern::screwEntries(frame, int(path->joints.size()), n, order);
    shape = denseShape(DenseRequest{q.batch, {6}, pattern, kCompactForm}, limit);
    checkWorkspace(int(path->joints.size()), order, frame, 0, batchThreads(q.count(), num_threads));
  }
  if (targets.several) {
    shape.insert(shape.begin(), py::ssize_t(paths.size()));
    long double bytes = sizeof(double);
    for (const py::ssize_t d : shape) bytes *= (long double)d;
    if (bytes > (long double)limit) {
      std::ostringstream os;
      os << "the dense order-" << order << " tensors of the " << paths.size() << " targets (";
      for (std::size_t k = 0; k < shape.size(); ++k) os << (k ? ", " : "") << shape[k];
      os << ") need " << bytes << " bytes, over the limit of " << limit
         << " bytes (max_bytes= or screwjet.set_memory_limit); ask for fewer targets at once";
      throw py::value_error(os.str());
    }
  }
  py::array_t<double> out = outputArray(out_obj, shape, q.array, limit);
  const std::size_t per = denseScalarCount(n, order);  // one configuration of one target
  double* o = out.mutable_data();
  std::atomic<bool> overflowed{false};  // checked on the compact block, while it is hot
  for (std::size_t t = 0; t < paths.size(); ++t) {
    const TreePathEntry& path = *paths[t];
    double* target_out = o + per * std::size_t(q.count()) * t;
    derivativesOfBatch(pathChain(path), q, &path.joints, frame, order, -1,
                       compactEntryCount(int(path.joints.size()), order, frame), num_threads,
                       [&](const Data& d, py::ssize_t b) {
                         const auto& block = d.derivatives[std::size_t(order)];
                         if (!allFinite(block.data(), std::size_t(block.size()))) overflowed = true;
                         writeTreeDense(block, frame, path.joints, n, order,
                                        target_out + per * std::size_t(b));
                       });
  }
  if (overflowed) throwOverflow("jacobian_derivative", {q.array});
  return out;
}

}  // namespace

void exposeDerivatives(py::module_& m) {
  py::class_<ScrewDerivatives>(
      m, "ScrewDerivatives",
      R"doc(The distinct nonzero partial derivatives of one order (compact form).

Attributes
----------
values : (6, m) array, or (B, 6, m) for a batch
    Column c is d^v X_i / dq_b1 ... dq_bv for the row c = (i, b_1, ..., b_v) of `index`,
    with X_i the joint screw in `frame` (rows (w, v)). Read-only.
index : (m, order + 1) int64 array
    Rows (i, b_1, ..., b_v), 0-based, b sorted ascending; canonical order: i ascending,
    then b in lexicographic order (spatial) or colex order, comparing the largest index
    first (body, hybrid). spatial: b_v < i; body: b_1 > i; hybrid: every multiset.
order, frame, dof, body
dense() : the (6, n, n, ..., n) tensor.)doc")
      .def_property_readonly("values", [](const ScrewDerivatives& d) { return d.values; })
      .def_property_readonly("index", &ScrewDerivatives::index)
      .def_readonly("order", &ScrewDerivatives::order)
      .def_readonly("dof", &ScrewDerivatives::dof)
      .def_property_readonly(
          "frame", [](const ScrewDerivatives& d) { return std::string(frameName(d.frame)); })
      .def_property_readonly("body",
                             [](const ScrewDerivatives& d) -> hints::OptionalInt {
                               if (d.body < 0) return py::none();
                               return py::int_(d.body);
                             })
      .def(
          "__len__", [](const ScrewDerivatives& d) { return d.entries; },
          "Number m of distinct entries.")
      .def("dense", &ScrewDerivatives::dense, py::arg("max_bytes") = py::none(),
           R"doc(The dense tensor D (6, n, n, ..., n) (or (B, 6, n, ...)), order trailing n-axes:
D[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av, symmetric in the a's, zero outside the
pattern. Its size is checked first: above max_bytes (default screwjet.get_memory_limit(),
1 GiB) it raises ValueError and points to the compact form. Returns a new array.)doc")
      .def("__repr__",
           [](const ScrewDerivatives& d) {
             return "ScrewDerivatives(order=" + std::to_string(d.order) + ", frame='"
                    + frameName(d.frame) + "', dof=" + std::to_string(d.dof)
                    + ", entries=" + std::to_string(d.entries) + ")";
           })
      .def(py::pickle(&screwDerivativesState, &screwDerivativesFromState));

  m.def(
      "screw_derivatives",
      [](const py::object& chain_arg, const hints::ArrayLike& q_obj, const hints::Int& order_arg,
         const hints::FrameLike& frame_obj, const hints::BodyTarget& body_obj,
         const hints::Int& threads_arg) -> OneOrList<ScrewDerivatives> {
        if (const PyTree* tree = treeArgument(chain_arg)) {
          return annotated<OneOrList<ScrewDerivatives>>(
              treeScrewDerivatives(*tree, q_obj, order_arg, frame_obj, body_obj, threads_arg));
        }
        const PyChain& c = objectArgument<PyChain>(chain_arg, "chain", "a screwjet.Chain");
        const int order = parseOrder(order_arg, 1, kMaxOrder);
        const int num_threads = parseThreads(threads_arg);
        const int n = c.chain().dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Frame frame = parseFrame(frame_obj);
        const int body = parseBody(body_obj, n);
        return annotated<OneOrList<ScrewDerivatives>>(
            py::cast(chainScrewDerivatives(c, q, nullptr, order, frame, body, num_threads)));
      },
      py::arg("chain"), py::arg("q"), py::arg("order"), py::arg("frame") = "spatial",
      py::arg("body") = py::none(), py::arg("num_threads") = 1,
      R"doc(Partial derivatives of order `order` of the joint screws at q, compact (MATH.md §4).

spatial: d^v S_i / dq_b1..dq_bv = [S_b1, [S_b2, ... [S_bv, S_i]]] for b_v < i, else 0;
body:    d^v J_i / dq_b1..dq_bv = [[[J_i, J_b1], J_b2], ... J_bv] for b_1 > i, else 0;
hybrid:  the Leibniz rule over H_i = S_i + N(p) S_i (every multiset is nonzero).
Each distinct spatial/body entry costs one Lie bracket of the order below.

Parameters
----------
chain : Chain
q : (n,) or (B, n) array
order : int
    1..screwjet.MAX_ORDER.
frame : {'spatial', 'body', 'hybrid'} or Frame
body : int, str or list, optional
    Target body r (body and hybrid frames are those of body r; only joints 0..r count).
    Tree (required): a frame (link) name, a body index or a list of them (a list of results):
    values over the target's path joints, index in tree joint numbers (the path's canonical
    order, each index renamed to its tree joint), dof and dense() the tree's.
num_threads : int
    Worker threads for a batch.

Returns
-------
ScrewDerivatives
    .values (6, m) / (B, 6, m), .index (m, order + 1), .dense(). m = C(n + v - 1, v + 1)
    for spatial and body, n C(n + v - 1, v) for hybrid.

Raises
------
ValueError
    Wrong shape, NaN/inf in q, order out of range, unknown frame, or a workspace over the
    memory limit (screwjet.set_memory_limit).)doc");

  m.def(
      "jacobian_derivative",
      [](const py::object& chain_arg, const hints::ArrayLike& q_obj, const hints::Int& order_arg,
         const hints::FrameLike& frame_obj, const hints::BodyTarget& body_obj,
         const hints::OptionalInt& max_bytes, const hints::Int& threads_arg,
         const py::object& out_obj) -> py::array_t<double> {
        if (const PyTree* tree = treeArgument(chain_arg)) {
          return annotated<py::array_t<double>>(treeJacobianDerivative(
              *tree, q_obj, order_arg, frame_obj, body_obj, max_bytes, threads_arg, out_obj));
        }
        const PyChain& c = objectArgument<PyChain>(chain_arg, "chain", "a screwjet.Chain");
        const int order = parseOrder(order_arg, 1, kMaxOrder);
        const int num_threads = parseThreads(threads_arg);
        const int n = c.chain().dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Frame frame = parseFrame(frame_obj);
        const int body = parseBody(body_obj, n);
        const int active = body < 0 ? n : body + 1;
        // The dense size first (its error points to the compact form), then the workspaces.
        const CompactPattern pattern = CompactPattern::screwEntries(frame, active, n, order);
        const std::size_t limit =
            out_obj.is_none() ? parseMaxBytes(max_bytes) : std::numeric_limits<std::size_t>::max();
        const std::vector<py::ssize_t> shape =
            denseShape(DenseRequest{q.batch, {6}, pattern, kCompactForm}, limit);
        checkWorkspace(active, order, frame, 0, batchThreads(q.count(), num_threads));
        py::array_t<double> out = outputArray(out_obj, shape, q.array, limit);
        const auto exporter = c.denseExporters()->get(frame, order, body);
        const std::size_t per = exporter->denseScalars(6);
        double* o = out.mutable_data();
        std::atomic<bool> overflowed{false};  // checked on the compact block, while it is hot
        derivativesOfBatch(c, q, nullptr, frame, order, body, pattern.columns(), num_threads,
                           [&](const Data& d, py::ssize_t b) {
                             const auto& block = d.derivatives[std::size_t(order)];
                             if (!allFinite(block.data(), std::size_t(block.size())))
                               overflowed = true;
                             exporter->write(block, o + per * std::size_t(b));
                           });
        if (overflowed) throwOverflow("jacobian_derivative", {q.array});
        return out;
      },
      py::arg("chain"), py::arg("q"), py::arg("order"), py::arg("frame") = "spatial",
      py::arg("body") = py::none(), py::arg("max_bytes") = py::none(), py::arg("num_threads") = 1,
      py::arg("out") = py::none(),
      R"doc(Dense derivative of the Jacobian: screw_derivatives(...).dense() in one call.

Returns D of shape (6, n, n, ..., n) (order trailing n-axes; (B, ...) for a batch) with
D[:, i, a_1, ..., a_v] = d^v X_i / dq_a1 ... dq_av. Order 1 is the kinematic Hessian:
D[:, i, j] = d J[:, i] / dq_j. Raises ValueError above max_bytes (default: the memory limit).
out: an array of exactly that shape (writeable, C-contiguous float64, not overlapping q) to
write D into and return instead of a new one; max_bytes does not apply to it. Reusing it
across calls spares the page faults of a fresh large array.
On a Tree, body= (required) is a link name, a body index or a list of them (a leading axis
per target); the axes are the tree's joints, zero off the target's path.)doc");

  m.def(
      "entry_count",
      [](const hints::Int& n_arg, const hints::Int& order_arg, const hints::FrameLike& frame) {
        const int n = int(parseInt(n_arg, "n", 0, std::numeric_limits<int>::max(),
                                   "a non-negative int joint count"));
        const int order = parseOrder(order_arg, 0, kMaxEntryCountOrder);
        return exactEntryCount(n, order, parseFrame(frame));
      },
      py::arg("n"), py::arg("order"), py::arg("frame") = "spatial",
      R"doc(Number of distinct nonzero order-`order` entries for n joints: C(n + v - 1, v + 1)
(spatial, body) or n C(n + v - 1, v) (hybrid); n for order 0.)doc");

  m.def(
      "derivative_index",
      [](const hints::Int& n_arg, const hints::Int& order_arg, const hints::FrameLike& frame) {
        const int n = int(
            parseInt(n_arg, "n", 1, std::numeric_limits<int>::max(), "an int joint count >= 1"));
        const int order = parseOrder(order_arg, 1, kMaxOrder);
        const Frame f = parseFrame(frame);
        const long double bytes = approximateEntryCount(n, order, f) * (order + 1) * 8;
        if (bytes > (long double)memoryLimit()) {
          std::ostringstream os;
          os << "derivative_index: the table needs " << bytes << " bytes, over the memory limit of "
             << memoryLimit() << " bytes; raise screwjet.set_memory_limit";
          throw py::value_error(os.str());
        }
        DerivativeIndex idx;
        buildIndexTable(compactEntryCount(n, order, f),
                        [&] { idx = derivativeIndex(f, n, order); });
        py::array_t<std::int64_t> out =
            emptyIndexArray({py::ssize_t(idx.rows()), py::ssize_t(idx.cols())});
        std::copy(idx.data(), idx.data() + idx.size(), out.mutable_data());
        return out;
      },
      py::arg("n"), py::arg("order"), py::arg("frame") = "spatial",
      R"doc(The (m, order + 1) rows (i, b_1, ..., b_v), ordered as ScrewDerivatives.index.)doc");
}

}  // namespace screwjet::python
