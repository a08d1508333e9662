// SPDX-License-Identifier: BSD-3-Clause
// forward_dynamics_derivatives: (dq''/dq, dq''/dq', dq''/dtau) of the forward dynamics;
// batched, GIL released.
#include "py_dynamic_model.hpp"

namespace screwjet::python {

void exposeForwardDynamicsDerivatives(py::module_& m) {
  m.def(
      "forward_dynamics_derivatives",
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const hints::ArrayLike& tau_obj, const hints::Int& threads_arg) {
        const StateArguments a =
            stateArguments(model_arg, threads_arg, q_obj, qd_obj, tau_obj, "tau");
        const int n = a.n;
        const std::vector<py::ssize_t> shape = withBatch(a.q.batch, {n, n});
        py::array_t<double> dq = emptyArray(shape), dv = emptyArray(shape),
                            dtau = emptyArray(shape);
        double* oq = dq.mutable_data();
        double* ov = dv.mutable_data();
        double* ot = dtau.mutable_data();
        // One configuration computes the 3 n^2 entries (and an n x 3n solve).
        runBatch(a.dm, a.dm.key(0, 0), a.q.count(), a.num_threads, 3.0L * n * n,
                 [&](DynamicsData& d, py::ssize_t b0, py::ssize_t b1) {
                   for (py::ssize_t b = b0; b < b1; ++b) {
                     computeForwardDynamicsDerivatives(a.dm.model, d, VecMap(a.q.row(b), n),
                                                       VecMap(a.qd.row(b), n),
                                                       VecMap(a.third.row(b), n));
                     const auto& out = d.forward_derivatives;
                     RowMap(oq + b * n * n, n, n) = out.leftCols(n);
                     RowMap(ov + b * n * n, n, n) = out.middleCols(n, n);
                     RowMap(ot + b * n * n, n, n) = out.rightCols(n);
                   }
                 });
        for (const auto& r : {dq, dv, dtau}) {
          requireFiniteResult(r, "forward_dynamics_derivatives",
                              {a.q.array, a.qd.array, a.third.array});
        }
        return py::make_tuple(dq, dv, dtau);
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("tau"), py::arg("num_threads") = 1,
      R"doc(Partial derivatives of the forward dynamics: (dq''/dq, dq''/dq', dq''/dtau).

Parameters
----------
model : DynamicModel
q, qd, tau : (n,) or (B, n) arrays (the same shape)

Returns
-------
tuple (dqdd_dq, dqdd_dqd, dqdd_dtau) of (n, n) arrays (or (B, n, n)): [i, k] =
d q''_i / dq_k, d q''_i / dq'_k and d q''_i / dtau_k, at q'' = forward_dynamics(model, q,
qd, tau); dqdd_dtau = M(q)^-1 (Pinocchio's computeABADerivatives).

Notes
-----
Analytic, from the identity inverse_dynamics(q, q', forward_dynamics(q, q', tau)) = tau
differentiated: dq''/dq = -M^-1 dtau/dq and dq''/dq' = -M^-1 dtau/dq', with the
inverse-dynamics derivatives (inverse_dynamics_derivatives) taken at that q''. One
Newton-Euler pass gives the bias, M (composite bodies) and q''; one Cholesky solve over
[-dtau/dq, -dtau/dq', I] gives the three blocks. Raises ValueError where M(q) is singular
(as forward_dynamics).)doc");
}

}  // namespace screwjet::python
