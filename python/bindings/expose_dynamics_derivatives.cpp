// SPDX-License-Identifier: BSD-3-Clause
// Derivatives of the motion equations: mass_matrix_derivatives (MassMatrixDerivatives),
// inverse_dynamics_derivatives, inverse_dynamics_time_derivatives, sea_motor_trajectory.
#include "conversions.hpp"
#include "dense_export.hpp"
#include "multiset_derivatives.hpp"
#include "py_dynamic_model.hpp"

namespace screwjet::python {

namespace {

// A joint vector of shape (n,) (its values are checked by the C++ function it goes to).
Eigen::VectorXd jointVector(const py::handle& obj, int n, const char* name) {
  const Array a = asArray(obj, name);
  requireShape(a, {n}, name);
  return VecMap(a.data(), n);
}

void checkOutput(long double bytes, const char* what) {
  if (bytes > (long double)memoryLimit()) {
    throw py::value_error(
        std::string(what) + ": the result needs " + std::to_string((double)bytes)
        + " bytes, over the memory limit of " + std::to_string(memoryLimit())
        + " bytes; lower the order, use compact=True or raise screwjet.set_memory_limit");
  }
}

}  // namespace

void exposeDynamicsDerivatives(py::module_& m) {
  m.def(
      "mass_matrix_derivatives",
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::Int& order_arg,
         const hints::Bool& compact_arg, const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
        const int order = parseOrder(order_arg, 1, kMaxOrder);
        const bool compact = parseFlag(compact_arg, "compact");
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Configurations q = asConfigurations(q_obj, n);
        const std::int64_t mcols = multisetEntryCount(n, order);
        const long double batch = (long double)std::max<py::ssize_t>(q.count(), 1);
        checkOutput((long double)n * n * mcols * 8 * batch, "mass_matrix_derivatives");
        const CompactPattern pattern = CompactPattern::multisets(n, n, order);
        const DenseRequest dense{q.batch, {n, n}, pattern, kMassCompactForm};
        std::vector<py::ssize_t> dense_shape;
        if (!compact) dense_shape = denseShape(dense, memoryLimit());  // before any work
        py::array_t<double> values = emptyArray(withBatch(q.batch, {n, n, py::ssize_t(mcols)}));
        double* o = values.mutable_data();
        // One configuration computes about n^2 entries per multiset.
        runBatch(dm, dm.key(0, order), q.count(), num_threads,
                 (long double)n * n * (long double)mcols,
                 [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
                   for (py::ssize_t b = b0; b < b1; ++b) {
                     computeMassMatrixDerivatives(dm.model, d, VecMap(q.row(b), n), order);
                     RowMap(o + b * n * n * mcols, n * n, mcols) =
                         d.mass_derivatives[std::size_t(order)];
                   }
                 });
        requireFiniteResult(values, "mass_matrix_derivatives", {q.array});
        if (compact) {
          makeReadOnly(values);
          return py::cast(makeMassMatrixDerivatives(values, order, n, q.batch));
        }
        py::array_t<double> full = emptyArray(dense_shape);
        exportDense(DenseExporter(pattern), values.data(), py::ssize_t(n) * n, q.count(),
                    full.mutable_data());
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
    False (default): the dense tensor. True: a MassMatrixDerivatives, one (n, n) matrix per
    distinct multiset.

Returns
-------
dense: (n, n, n, ..., n) array (v trailing joint axes; or (B, ...)) with
D[i, j, a_1, ..., a_v] = d^v M_ij / dq_a1 ... dq_av, symmetric in (i, j) and in the a's.
compact: MassMatrixDerivatives with read-only .values (n, n, m) (or (B, n, n, m)),
m = C(n + v - 1, v), and .index (m, v) int64: values[:, :, c] = d^v M / dq_b1 ... dq_bv for
the sorted multiset b = index[c], colex order (as FkDerivatives.index); .dense() is the dense
tensor.

Notes
-----
The Leibniz rule over M = sum_r J_r^T M_r J_r (MATH.md §7.5):
d_a M_ij = sum_r sum_{g subset of a} mult(g) (d_g J_{r,i})^T M_r d_{a-g} J_{r,j}, with the
body-frame derivatives d_g J_{r,i} = [[[J_{r,i}, J_{r,g_1}], ...], J_{r,g_u}] (nonzero for
i < g_1 <= ... <= g_u <= r; MATH.md §4). d_a M_ij = 0 unless min(a) > min(i, j).)doc");

  m.def(
      "inverse_dynamics_derivatives",
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const hints::ArrayLike& qdd_obj, const hints::Int& threads_arg) {
        const StateArguments a =
            stateArguments(model_arg, threads_arg, q_obj, qd_obj, qdd_obj, "qdd");
        const int n = a.n;
        py::array_t<double> dq = emptyArray(withBatch(a.q.batch, {n, n}));
        py::array_t<double> dv = emptyArray(withBatch(a.q.batch, {n, n}));
        double* oq = dq.mutable_data();
        double* ov = dv.mutable_data();
        runBatch(a.dm, a.dm.key(0, 0), a.q.count(), a.num_threads, (long double)n * n,
                 [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
                   for (py::ssize_t b = b0; b < b1; ++b) {
                     computeInverseDynamicsDerivatives(a.dm.model, d, VecMap(a.q.row(b), n),
                                                       VecMap(a.qd.row(b), n),
                                                       VecMap(a.third.row(b), n));
                     RowMap(oq + b * n * n, n, n) = d.dtau_dq;
                     RowMap(ov + b * n * n, n, n) = d.dtau_dv;
                   }
                 });
        for (const auto* r : {&dq, &dv}) {
          requireFiniteResult(*r, "inverse_dynamics_derivatives",
                              {a.q.array, a.qd.array, a.third.array});
        }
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
      [](const py::object& model_arg, const hints::ArrayLike& qs_obj,
         const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Motion qs = asMotion(qs_obj, n, 3, kMaxOrder + 3, "k + 3");
        const int k = qs.rows - 3;
        py::array_t<double> out = emptyArray(withBatch(qs.batch, {k + 1, n}));
        double* o = out.mutable_data();
        runBatch(dm, dm.key(k, 0), qs.count(), num_threads, (long double)n * (k + 1),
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
      [](const py::object& model_arg, const hints::ArrayLike& qs_obj, const py::object& K_obj,
         const py::object& B_obj, const hints::Int& threads_arg) {
        const PyDynamicModel& dm = modelArgument(model_arg);
        const int num_threads = parseThreads(threads_arg);
        const int n = dm.model.dof();
        const Motion qs = asMotion(qs_obj, n, 5, kMaxOrder + 3, "k + 5");
        // Their values (finite, K > 0, B >= 0) are checked by computeSeaMotorTrajectory.
        const Eigen::VectorXd K = jointVector(K_obj, n, "stiffness");
        const Eigen::VectorXd B = jointVector(B_obj, n, "motor_inertia");
        const int k = qs.rows - 5;
        py::array_t<double> theta = emptyArray(withBatch(qs.batch, {k + 3, n}));
        py::array_t<double> tau_m = emptyArray(withBatch(qs.batch, {k + 1, n}));
        double* ot = theta.mutable_data();
        double* om = tau_m.mutable_data();
        runBatch(dm, dm.key(k + 2, 0), qs.count(), num_threads, (long double)n * (k + 3),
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
