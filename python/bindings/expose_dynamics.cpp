// SPDX-License-Identifier: BSD-3-Clause
// The motion equations (MATH.md §7.5): mass_matrix, coriolis_matrix, gravity_torques,
// inverse_dynamics, forward_dynamics; batched, GIL released.
#include <cctype>

#include "py_dynamic_model.hpp"

namespace screwjet::python {

namespace {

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
  // One configuration is about n derivative entries of work (the joint screws).
  runBatch(dm, dm.key(0, 0), q.count(), num_threads, dm.model.dof(),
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
    throw py::value_error("form: expected 'lie' or 'christoffel', got '" + obj.cast<std::string>()
                          + "'");
  }
  throw ArgumentTypeError("form: expected 'lie' or 'christoffel', got "
                          + std::string(py::str(py::type::of(obj).attr("__name__"))));
}

}  // namespace

void exposeDynamics(py::module_& m) {
  m.def(
      "mass_matrix",
      [](const py::object& model_arg, const hints::ArrayLike& q_obj,
         const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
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
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const py::object& form_obj, const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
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
      [](const py::object& model_arg, const hints::ArrayLike& q_obj,
         const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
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
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const hints::ArrayLike& qdd_obj, const hints::Int& threads_arg) {
        const StateArguments a =
            stateArguments(model_arg, threads_arg, q_obj, qd_obj, qdd_obj, "qdd");
        const int n = a.n;
        return perConfiguration(
            a.dm, a.q, {n}, a.num_threads, "inverse_dynamics",
            {a.q.array, a.qd.array, a.third.array},
            [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeInverseDynamics(a.dm.model, d, VecMap(a.q.row(b), n), VecMap(a.qd.row(b), n),
                                     VecMap(a.third.row(b), n));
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
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const hints::ArrayLike& tau_obj, const hints::Int& threads_arg) {
        const StateArguments a =
            stateArguments(model_arg, threads_arg, q_obj, qd_obj, tau_obj, "tau");
        const int n = a.n;
        return perConfiguration(
            a.dm, a.q, {n}, a.num_threads, "forward_dynamics",
            {a.q.array, a.qd.array, a.third.array},
            [&](DynamicsData & d, py::ssize_t b) -> const auto& {
              computeForwardDynamics(a.dm.model, d, VecMap(a.q.row(b), n), VecMap(a.qd.row(b), n),
                                     VecMap(a.third.row(b), n));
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
}

}  // namespace screwjet::python
