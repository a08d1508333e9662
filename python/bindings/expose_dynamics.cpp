// SPDX-License-Identifier: BSD-3-Clause
// Motion equations (MATH.md §7.5): Inertia, DynamicModel, mass_matrix, coriolis_matrix,
// gravity_torques, inverse_dynamics, forward_dynamics, mass_matrix_derivatives,
// inverse_dynamics_derivatives, inverse_dynamics_time_derivatives, sea_motor_trajectory;
// batched, GIL released.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cctype>

#include "chain_state.hpp"
#include "common.hpp"
#include "conversions.hpp"
#include "lifecycle.hpp"

namespace screwjet::python {

namespace {

/// A DynamicModel with its own workspace pool (a PyChain holding a copy of the chain).
struct PyDynamicModel {
  PyChain chain;  // keeps the recipe of the chain it was given, for pickling
  DynamicModel model;
  PyDynamicModel(const PyChain& c, std::vector<Inertia> inertias, const Vector3<double>& gravity)
      : chain(c.chain(), c.recipe()), model(c.chain(), std::move(inertias), gravity) {}
};

// The mass's type is checked here, its value by Inertia's constructor.
Inertia makeInertia(const py::handle& mass_arg, const py::handle& com, const py::handle& inertia) {
  const double mass = parseNumber(mass_arg, "mass", "a finite number >= 0");
  const Array I = asArray(inertia, "inertia");
  requireShape(I, {3, 3}, "inertia");
  requireFinite(I, "inertia");
  const Matrix3<double> Ic =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(I.data());
  return Inertia(mass, vector3(com, "com"), Ic);
}

std::unique_ptr<PyDynamicModel> makeDynamicModel(const py::handle& chain_arg,
                                                 const py::handle& inertias,
                                                 const py::handle& gravity) {
  const PyChain& chain = objectArgument<PyChain>(chain_arg, "chain", "a screwjet.Chain");
  const char* expected = "a sequence of screwjet.Inertia";
  if (!py::isinstance<py::sequence>(inertias) || py::isinstance<py::str>(inertias)
      || py::isinstance<py::bytes>(inertias)) {
    wrongType("inertias", expected, inertias);
  }
  const py::ssize_t size = PySequence_Size(inertias.ptr());  // -1 for a 0-d numpy array
  if (size < 0) {
    PyErr_Clear();
    wrongType("inertias", expected, inertias);
  }
  std::vector<Inertia> list;
  const auto seq = py::reinterpret_borrow<py::sequence>(inertias);
  for (py::ssize_t r = 0; r < size; ++r) {
    const std::string name = "inertias[" + std::to_string(r) + "]";
    list.push_back(objectArgument<Inertia>(seq[py::size_t(r)], name.c_str(), "a screwjet.Inertia"));
  }
  return std::make_unique<PyDynamicModel>(chain, std::move(list), vector3(gravity, "gravity"));
}

py::tuple inertiaState(const Inertia& I) {
  return py::make_tuple(1, I.mass(), Eigen::Vector3d(I.com()), Eigen::Matrix3d(I.inertia()));
}

Inertia inertiaFromState(const py::handle& state) {
  return rebuildFromState("Inertia", [&] {
    const py::tuple t = checkedState(state, 4);
    return makeInertia(t[1], t[2], t[3]);
  });
}

// Workspace keys (see makeWorkspace<DynamicsData>): Spatial + k for time order k, Body + v for
// mass-matrix derivative order v.
constexpr Frame kTimeKey = Frame::Spatial;
constexpr Frame kDerivativeKey = Frame::Body;

/// Joint vectors that must share the batch shape of `like`.
Configurations alike(const py::handle& obj, const Configurations& like, int n, const char* name,
                     const char* like_name) {
  Configurations c = asConfigurations(obj, n, name);
  if (c.batch != like.batch) {
    throw py::value_error(std::string(name) + ": expected the shape of " + like_name + " " +
                          shapeOf(like.array) + ", got " + shapeOf(c.array));
  }
  return c;
}

std::vector<py::ssize_t> withBatch(py::ssize_t batch, std::vector<py::ssize_t> tail) {
  if (batch >= 0) tail.insert(tail.begin(), batch);
  return tail;
}

using VecMap = Eigen::Map<const Eigen::VectorXd>;
using RowMap = Eigen::Map<RowMatrixX<double>>;

/// One result of shape {rows} or {rows, cols} per configuration, with the batch axis in
/// front for a batch: compute(d, b) runs the algorithm on configuration b and returns the
/// Eigen vector or matrix in d that holds its result.
template <typename Compute>
py::array_t<double> perConfiguration(const PyDynamicModel& dm,
                                     const Configurations& q,
                                     const std::vector<py::ssize_t>& shape,
                                     int num_threads,
                                     const char* function,
                                     std::initializer_list<py::handle> inputs,
                                     Compute&& compute) {
  py::array_t<double> out = emptyArray(withBatch(q.batch, shape));
  const py::ssize_t rows = shape[0], cols = shape.size() > 1 ? shape[1] : 1;
  double* o = out.mutable_data();
  runBatch<DynamicsData>(dm.chain, kTimeKey, 0, -1, q.count(), num_threads,
                         [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
                           for (py::ssize_t b = b0; b < b1; ++b) {
                             RowMap(o + b * rows * cols, rows, cols) = compute(d, b);
                           }
                         });
  requireFiniteResult(out, function, inputs);
  return out;
}

CoriolisForm parseForm(const py::handle& obj) {
  if (PyUnicode_Check(obj.ptr())) {
    std::string s = obj.cast<std::string>();
    for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (s == "lie") return CoriolisForm::Lie;
    if (s == "christoffel") return CoriolisForm::Christoffel;
    throw py::value_error("form: expected 'lie' or 'christoffel', got '" + obj.cast<std::string>() + "'");
  }
  throw ArgumentTypeError("form: expected 'lie' or 'christoffel', got "
                          + std::string(py::str(py::type::of(obj).attr("__name__"))));
}


Eigen::VectorXd jointVector(const py::handle& obj, int n, const char* name) {
  const Array a = asArray(obj, name);
  requireShape(a, {n}, name);
  requireFinite(a, name);
  return VecMap(a.data(), n);
}

void checkOutput(long double bytes, const char* what) {
  if (bytes > (long double)memoryLimit()) {
    throw py::value_error(std::string(what) + ": the result needs " + std::to_string((double)bytes) +
                          " bytes, over the memory limit of " + std::to_string(memoryLimit()) +
                          " bytes; lower the order, use compact=True or raise screwjet.set_memory_limit");
  }
}

}  // namespace

void exposeDynamics(py::module_& m) {
  py::class_<Inertia>(m, "Inertia", R"doc(Inertia of one rigid body, in its body frame.

Parameters
----------
mass : float
    m >= 0 (kg); 0 for a massless body (a URDF link without <inertial>),
    with a zero inertia.
com : (3,) array
    Centre of mass c in the body frame (m).
inertia : (3, 3) array
    Rotational inertia I_c about the centre of mass, body axes (kg m^2): symmetric positive
    definite with principal moments satisfying the triangle inequality I_1 + I_2 >= I_3
    (the URDF <inertial> block, with its origin's rotation applied).

Raises
------
ValueError
    For a negative mass, a mass 0 with a nonzero inertia, non-finite numbers or an inertia
    that no rigid body has.

Notes
-----
matrix() is the 6x6 M_r in (w, v) ordering at the body origin (MATH.md §7.5):
[[I_c - m skew(c) skew(c), m skew(c)], [-m skew(c), m I]]. Pinocchio's Inertia.matrix()
is the same matrix with (v, w) ordering.)doc")
      .def(py::init([](const py::object& mass, const py::object& com, const py::object& inertia) {
             return makeInertia(mass, com, inertia);
           }),
           py::arg("mass"), py::arg("com"), py::arg("inertia"))
      .def_property_readonly("mass", &Inertia::mass, "m (kg).")
      .def_property_readonly(
          "com", [](const Inertia& I) { return Eigen::Vector3d(I.com()); },
          "(3,) centre of mass, body frame.")
      .def_property_readonly(
          "inertia", [](const Inertia& I) { return Eigen::Matrix3d(I.inertia()); },
          "(3, 3) rotational inertia about the centre of mass, body axes.")
      .def(
          "matrix", [](const Inertia& I) { return Eigen::Matrix<double, 6, 6>(I.matrix()); },
          "(6, 6) M_r at the body origin, (w, v) ordering (MATH.md §7.5).")
      .def("__repr__",
           [](const Inertia& I) {
             return "Inertia(mass=" + std::to_string(I.mass()) + ", com=("
                    + std::to_string(I.com()(0)) + ", " + std::to_string(I.com()(1)) + ", "
                    + std::to_string(I.com()(2)) + "))";
           })
      .def(py::pickle(&inertiaState, &inertiaFromState));

  py::class_<PyDynamicModel>(m, "DynamicModel",
                             R"doc(A chain with the inertia of each body and gravity.

Parameters
----------
chain : Chain
inertias : sequence of n Inertia
    inertias[r] is body r's, in body r's frame (the frame of body_poses(chain, q)[r]).
gravity : (3,) array
    Gravity in the base (spatial) frame, default (0, 0, -9.81) as in URDF and Pinocchio.

Immutable; may be shared by threads. Workspaces are pooled per model.)doc")
      .def(py::init([](const py::object& chain, const py::object& inertias,
                       const py::object& gravity) {
             return makeDynamicModel(chain, inertias, gravity);
           }),
           py::arg("chain"), py::arg("inertias"),
           py::arg("gravity") = py::make_tuple(0.0, 0.0, -9.81))
      .def_property_readonly("dof", [](const PyDynamicModel& d) { return d.model.dof(); })
      .def_property_readonly(
          "chain",
          [](const PyDynamicModel& d) { return PyChain(d.chain.chain(), d.chain.recipe()); },
          "A copy of the chain.")
      .def_property_readonly("inertias", [](const PyDynamicModel& d) { return d.model.inertias(); })
      .def_property_readonly(
          "gravity", [](const PyDynamicModel& d) { return Eigen::Vector3d(d.model.gravity()); })
      .def(py::pickle(
          [](const PyDynamicModel& d) {
            py::list inertias;
            for (const Inertia& I : d.model.inertias()) inertias.append(inertiaState(I));
            return py::make_tuple(1, chainState(d.chain), py::tuple(inertias),
                                  Eigen::Vector3d(d.model.gravity()));
          },
          [](const py::object& state) {
            return rebuildFromState("DynamicModel", [&] {
              const py::tuple t = checkedState(state, 4);
              const py::object chain = py::cast(chainFromState(t[1]));
              if (!PyTuple_Check(t[2].ptr())) {
                throw py::value_error("inertias: expected a tuple of Inertia states");
              }
              py::list inertias;
              for (const py::handle& item : t[2]) {
                inertias.append(py::cast(inertiaFromState(item)));
              }
              return makeDynamicModel(chain, inertias, t[3]);
            });
          }));

  m.def(
      "mass_matrix",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        return perConfiguration(
            dm, q, {n, n}, num_threads, "mass_matrix",
            {q.array}, [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeMassMatrix(dm.model, d, VecMap(q.row(b), n));
              return d.mass;
            });
      },
      py::arg("model"), py::arg("q"), py::arg("num_threads") = 1,
      R"doc(Joint-space mass (inertia) matrix M(q) = sum_r J_r^T M_r J_r (MATH.md §7.5).

Parameters
----------
model : DynamicModel
q : (n,) or (B, n) array

Returns
-------
(n, n) array (or (B, n, n)), symmetric positive definite. J_r is body r's body Jacobian
(jacobian(chain, q, 'body', body=r)); computed by composite rigid bodies,
M_ij = S_i^T Ic_j S_j (i <= j), in O(n^2) (Pinocchio's crba).)doc");

  m.def(
      "coriolis_matrix",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& qd_obj,
         const py::object& form_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Configurations qd = alike(qd_obj, q, n, "qd", "q");
        const CoriolisForm form = parseForm(form_obj);
        return perConfiguration(
            dm, q, {n, n}, num_threads, "coriolis_matrix",
            {q.array, qd.array}, [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeCoriolisMatrix(dm.model, d, VecMap(q.row(b), n), VecMap(qd.row(b), n), form);
              return d.coriolis;
            });
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("form") = "lie",
      py::arg("num_threads") = 1,
      R"doc(Coriolis/centrifugal matrix C(q, q'): the motion equations are M q'' + C q' + g = tau.

Parameters
----------
model : DynamicModel
q, qd : (n,) or (B, n) arrays (the same shape)
form : {'lie', 'christoffel'}
    'lie' (default): the Lie-group form of MATH.md §7.5,
    C = sum_r J_r^T (M_r dJ_r/dt - ad(V^b_r)^T M_r J_r), with body Jacobians J_r and body
    twists V^b_r = J_r q'.
    'christoffel': C_ij = sum_k Gamma_ijk q'_k with the Christoffel symbols
    Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2, for which M' - 2C is
    skew-symmetric (passivity) and d(C q')/dq' = 2C; Pinocchio's computeCoriolisMatrix.

Returns
-------
(n, n) array (or (B, n, n)). Both forms give the same C q' (the Coriolis and centrifugal
torques); they differ by a matrix that vanishes on q'. Computed in O(n^2) by suffix sums
over the bodies in the spatial frame (see dynamics.hpp).)doc");

  m.def(
      "gravity_torques",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        return perConfiguration(
            dm, q, {n}, num_threads, "gravity_torques",
            {q.array}, [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeGravityTorques(dm.model, d, VecMap(q.row(b), n));
              return d.gravity_torques;
            });
      },
      py::arg("model"), py::arg("q"), py::arg("num_threads") = 1,
      R"doc(Gravity torques g(q) = dU/dq, U the potential energy -sum_r m_r gravity . c_r(q).

Parameters
----------
model : DynamicModel
q : (n,) or (B, n) array

Returns
-------
(n,) array (or (B, n)): the torques that hold the chain still at q (Pinocchio's
computeGeneralizedGravity).)doc");

  m.def(
      "inverse_dynamics",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& qd_obj,
         const py::object& qdd_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Configurations qd = alike(qd_obj, q, n, "qd", "q");
        const Configurations qdd = alike(qdd_obj, q, n, "qdd", "q");
        return perConfiguration(
            dm, q, {n}, num_threads, "inverse_dynamics",
            {q.array, qd.array, qdd.array}, [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeInverseDynamics(dm.model, d, VecMap(q.row(b), n), VecMap(qd.row(b), n),
                                     VecMap(qdd.row(b), n));
              return d.tau;
            });
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("num_threads") = 1,
      R"doc(Inverse dynamics tau = M(q) q'' + C(q, q') q' + g(q), recursive Newton-Euler in O(n).

Parameters
----------
model : DynamicModel
q, qd, qdd : (n,) or (B, n) arrays (the same shape)

Returns
-------
(n,) array (or (B, n)) of joint torques (forces for prismatic joints). Forward pass
V_r = V_{r-1} + S_r q'_r, A_r = A_{r-1} + S_r q''_r + [V_r, S_r] q'_r from A = (0, -g);
F_r = M^s_r A_r - ad(V_r)^T M^s_r V_r; tau_i = S_i . sum_{r >= i} F_r (spatial frame;
Pinocchio's rnea).)doc");

  m.def(
      "forward_dynamics",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& qd_obj,
         const py::object& tau_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Configurations qd = alike(qd_obj, q, n, "qd", "q");
        const Configurations tau = alike(tau_obj, q, n, "tau", "q");
        return perConfiguration(
            dm, q, {n}, num_threads, "forward_dynamics",
            {q.array, qd.array, tau.array}, [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeForwardDynamics(dm.model, d, VecMap(q.row(b), n), VecMap(qd.row(b), n),
                                     VecMap(tau.row(b), n));
              return d.qdd;
            });
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("tau"), py::arg("num_threads") = 1,
      R"doc(Forward dynamics q'' = M(q)^-1 (tau - C(q, q') q' - g(q)).

Parameters
----------
model : DynamicModel
q, qd, tau : (n,) or (B, n) arrays (the same shape)

Returns
-------
(n,) array (or (B, n)): the joint accelerations; inverse_dynamics(model, q, qd, result)
gives tau back. One Newton-Euler pass for the bias C q' + g, M by composite bodies and a
Cholesky solve (Pinocchio's aba gives the same numbers).)doc");

  m.def(
      "mass_matrix_derivatives",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& order_arg,
         const py::object& compact_arg, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int order = parseOrder(order_arg, 1, kMaxOrder);
        const bool compact = parseFlag(compact_arg, "compact");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const std::int64_t mcols = internal::multisetCount(n, order);
        const long double batch = (long double)std::max<py::ssize_t>(q.count(), 1);
        checkOutput((long double)n * n * mcols * 8 * batch, "mass_matrix_derivatives");
        long double dense = (long double)n * n * 8 * batch;
        for (int v = 0; v < order; ++v) dense *= n;
        if (!compact) checkOutput(dense, "mass_matrix_derivatives (dense)");
        py::array_t<double> values = emptyArray(withBatch(q.batch, {n, n, py::ssize_t(mcols)}));
        double* o = values.mutable_data();
        runBatch<DynamicsData>(
            dm.chain, kDerivativeKey, order, -1, q.count(), num_threads,
            [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
              for (py::ssize_t b = b0; b < b1; ++b) {
                computeMassMatrixDerivatives(dm.model, d, VecMap(q.row(b), n), order);
                Eigen::Map<RowMatrixX<double>>(o + b * n * n * mcols, n * n, mcols) =
                    d.mass_derivatives[std::size_t(order)];
              }
            });
        requireFiniteResult(values, "mass_matrix_derivatives", {q.array});
        if (compact) {
          py::array_t<std::int64_t> index({py::ssize_t(mcols), py::ssize_t(order)});
          auto idx = index.mutable_unchecked<2>();
          internal::forEachMultiset(n, order, [&](const int* b, std::int64_t c) {
            for (int k = 0; k < order; ++k) idx(c, k) = b[k];
          });
          return py::object(py::make_tuple(values, index));
        }
        std::vector<py::ssize_t> shape{n, n};
        for (int v = 0; v < order; ++v) shape.push_back(n);
        py::array_t<double> full = emptyArray(withBatch(q.batch, shape));
        double* f = full.mutable_data();
        py::ssize_t per = 1;
        for (int v = 0; v < order; ++v) per *= n;
        const internal::BinomialTable C(n + order + 1, order + 1);
        std::vector<int> a(std::size_t(order), 0), sorted(std::size_t(order), 0);
        std::vector<std::int64_t> rank(static_cast<std::size_t>(per));
        for (py::ssize_t t = 0; t < per; ++t) {  // a_1..a_v, last index fastest
          py::ssize_t x = t;
          for (int k = order - 1; k >= 0; --k) {
            a[std::size_t(k)] = int(x % n);
            x /= n;
          }
          sorted = a;
          std::sort(sorted.begin(), sorted.end());
          rank[std::size_t(t)] = internal::colexRank(sorted.data(), order, 0, C);
        }
        for (py::ssize_t b = 0; b < q.count(); ++b)
          for (py::ssize_t ij = 0; ij < py::ssize_t(n) * n; ++ij)
            for (py::ssize_t t = 0; t < per; ++t)
              f[(b * n * n + ij) * per + t] = o[(b * n * n + ij) * mcols + rank[std::size_t(t)]];
        return py::object(full);
      },
      py::arg("model"), py::arg("q"), py::arg("order") = 1, py::arg("compact") = false,
      py::arg("num_threads") = 1,
      R"doc(Partial derivatives of order v of the mass matrix, from the screw derivatives.

Parameters
----------
model : DynamicModel
q : (n,) or (B, n) array
order : int
    v in 1..screwjet.MAX_ORDER.
compact : bool
    False (default): the dense tensor. True: one (n, n) matrix per distinct multiset.

Returns
-------
dense: (n, n, n, ..., n) array (v trailing joint axes; or (B, ...)) with
D[i, j, a_1, ..., a_v] = d^v M_ij / dq_a1 ... dq_av, symmetric in (i, j) and in the a's.
compact: a tuple (values, index): values (n, n, m) (or (B, n, n, m)), m = C(n + v - 1, v),
values[:, :, c] = d^v M / dq_b for the sorted multiset b = index[c]; index (m, v) int64,
the multisets in colex order (the order of fk_derivatives' index).

Notes
-----
The Leibniz rule over M = sum_r J_r^T M_r J_r (MATH.md §7.5):
d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r d_{a-g} J_{r,j}, with the
body-frame derivatives d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...], J_{r,g_u}] (nonzero for
i < g_1 <= ... <= g_u <= r; MATH.md §4). d_a M_ij = 0 unless min(a) > min(i, j).)doc");

  m.def(
      "inverse_dynamics_derivatives",
      [](const py::object& model_arg, const py::object& q_obj, const py::object& qd_obj,
         const py::object& qdd_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const Configurations qd = alike(qd_obj, q, n, "qd", "q");
        const Configurations qdd = alike(qdd_obj, q, n, "qdd", "q");
        py::array_t<double> dq = emptyArray(withBatch(q.batch, {n, n}));
        py::array_t<double> dv = emptyArray(withBatch(q.batch, {n, n}));
        double* oq = dq.mutable_data();
        double* ov = dv.mutable_data();
        runBatch<DynamicsData>(dm.chain, kTimeKey, 0, -1, q.count(), num_threads,
                               [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
                                 for (py::ssize_t b = b0; b < b1; ++b) {
                                   computeInverseDynamicsDerivatives(
                                       dm.model, d, VecMap(q.row(b), n), VecMap(qd.row(b), n),
                                       VecMap(qdd.row(b), n));
                                   RowMap(oq + b * n * n, n, n) = d.dtau_dq;
                                   RowMap(ov + b * n * n, n, n) = d.dtau_dv;
                                 }
                               });
        requireFiniteResult(dq, "inverse_dynamics_derivatives", {q.array, qd.array, qdd.array});
        requireFiniteResult(dv, "inverse_dynamics_derivatives", {q.array, qd.array, qdd.array});
        return py::make_tuple(dq, dv);
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("num_threads") = 1,
      R"doc(Partial derivatives of the inverse dynamics: (d tau / dq, d tau / dq').

Parameters
----------
model : DynamicModel
q, qd, qdd : (n,) or (B, n) arrays (the same shape)

Returns
-------
tuple (dtau_dq, dtau_dqd) of (n, n) arrays (or (B, n, n)): [i, k] = d tau_i / dq_k and
d tau_i / dq'_k (Pinocchio's computeRNEADerivatives; d tau / dq'' is mass_matrix). Analytic,
O(n^2): joint k turns the bodies beyond it by S_k, so dS_i/dq_k = [S_k, S_i] (MATH.md §4) and
the Newton-Euler quantities change by brackets (see dynamics.hpp).
d tau / dq' = 2 coriolis_matrix(..., form='christoffel').)doc");

  m.def(
      "inverse_dynamics_time_derivatives",
      [](const py::object& model_arg, const py::object& qs_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Motion qs = asMotion(qs_obj, n, 3, kMaxOrder + 3, "k + 3");
        const int k = qs.rows - 3;
        py::array_t<double> out = emptyArray(withBatch(qs.batch, {k + 1, n}));
        double* o = out.mutable_data();
        runBatch<DynamicsData>(
            dm.chain, kTimeKey, k, -1, qs.count(), num_threads,
            [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
              for (py::ssize_t b = b0; b < b1; ++b) {
                computeInverseDynamicsTimeDerivatives(dm.model, d, qs.sample(b, n));
                RowMap(o + b * (k + 1) * n, k + 1, n) = d.tau_rates.topRows(k + 1);
              }
            });
        requireFiniteResult(out, "inverse_dynamics_time_derivatives", {qs.array});
        return out;
      },
      py::arg("model"), py::arg("qs"), py::arg("num_threads") = 1,
      R"doc(tau, tau', ..., tau^(k) of the inverse dynamics along a joint trajectory.

Parameters
----------
model : DynamicModel
qs : (k + 3, n) or (B, k + 3, n) array
    Rows q, q', q'', ..., q^(k+2) at one instant, k = 0..screwjet.MAX_ORDER.

Returns
-------
(k + 1, n) array (or (B, k + 1, n)): row l = d^l tau / dt^l; row 0 is
inverse_dynamics(model, q, q', q'').

Notes
-----
The Newton-Euler recursion differentiated in time with the Leibniz rule, on the twist
derivatives of MATH.md §6 (S_i^(m), V_i^(l)): (M^s)' = -(ad(V)^T M^s + M^s ad(V)),
h = M^s V, F = h' + M^s (0, -g), tau_i^(l) = sum_j C(l, j) S_i^(j) . Fc_i^(l-j).)doc");

  m.def(
      "sea_motor_trajectory",
      [](const py::object& model_arg, const py::object& qs_obj, const py::object& K_obj,
         const py::object& B_obj, const py::object& threads_arg) {
        const PyDynamicModel& dm =
            objectArgument<PyDynamicModel>(model_arg, "model", "a screwjet.DynamicModel");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Motion qs = asMotion(qs_obj, n, 5, kMaxOrder + 3, "k + 5");
        const Eigen::VectorXd K = jointVector(K_obj, n, "stiffness");
        const Eigen::VectorXd B = jointVector(B_obj, n, "motor_inertia");
        if (!(K.minCoeff() > 0))
          throw py::value_error("stiffness: expected positive spring constants");
        if (!(B.minCoeff() >= 0))
          throw py::value_error("motor_inertia: expected non-negative inertias");
        const int k = qs.rows - 5;
        py::array_t<double> theta = emptyArray(withBatch(qs.batch, {k + 3, n}));
        py::array_t<double> tau_m = emptyArray(withBatch(qs.batch, {k + 1, n}));
        double* ot = theta.mutable_data();
        double* om = tau_m.mutable_data();
        runBatch<DynamicsData>(
            dm.chain, kTimeKey, k + 2, -1, qs.count(), num_threads,
            [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
              for (py::ssize_t b = b0; b < b1; ++b) {
                computeSeaMotorTrajectory(dm.model, d, qs.sample(b, n), K, B);
                RowMap(ot + b * (k + 3) * n, k + 3, n) = d.motor_positions.topRows(k + 3);
                RowMap(om + b * (k + 1) * n, k + 1, n) = d.motor_torques.topRows(k + 1);
              }
            });
        requireFiniteResult(theta, "sea_motor_trajectory", {qs.array, K_obj, B_obj});
        requireFiniteResult(tau_m, "sea_motor_trajectory", {qs.array, K_obj, B_obj});
        return py::make_tuple(theta, tau_m);
      },
      py::arg("model"), py::arg("qs"), py::arg("stiffness"), py::arg("motor_inertia"),
      py::arg("num_threads") = 1,
      R"doc(Motor trajectory of series elastic actuators that realises a link trajectory.

Parameters
----------
model : DynamicModel
    The rigid links.
qs : (k + 5, n) or (B, k + 5, n) array
    Rows q, q', ..., q^(k+4) of the desired link motion (k >= 0; at least 5 rows).
stiffness : (n,) array
    Joint spring constants K_i > 0.
motor_inertia : (n,) array
    Motor (rotor) inertias B_i >= 0, reflected to the joint side.

Returns
-------
tuple (theta, tau_m): theta (k + 3, n) rows theta, theta', ..., theta^(k+2) of the motor
positions, tau_m (k + 1, n) rows tau_m, ..., tau_m^(k) of the motor torques (leading B for
a batch).

Notes
-----
The model M q'' + C q' + g = K (theta - q), B theta'' + K (theta - q) = tau_m is flat in
the link positions: with tau^(l) from inverse_dynamics_time_derivatives,
theta^(l) = q^(l) + K^-1 tau^(l) and tau_m = B theta'' + tau, which needs tau and tau''
(hence q to q'''').)doc");
}

}  // namespace screwjet::python
