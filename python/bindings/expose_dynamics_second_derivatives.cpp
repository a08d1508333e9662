// SPDX-License-Identifier: BSD-3-Clause
// inverse_dynamics_second_derivatives: the second-order partial derivatives of the inverse
// dynamics and dM/dq (algorithm/dynamics_second_derivatives.hpp).
#include <string>

#include "py_dynamic_model.hpp"

namespace screwjet::python {

void exposeDynamicsSecondDerivatives(py::module_& m) {
  m.def(
      "inverse_dynamics_second_derivatives",
      [](const py::object& model_arg, const hints::ArrayLike& q_obj, const hints::ArrayLike& qd_obj,
         const hints::ArrayLike& qdd_obj, const hints::Int& threads_arg) {
        const StateArguments a =
            stateArguments(model_arg, threads_arg, q_obj, qd_obj, qdd_obj, "qdd");
        const int n = a.n;
        // four n^3 results per configuration, and a workspace of about as much per thread
        const long double cube = (long double)n * n * n * 8;
        const long double bytes = 4 * cube * (long double)std::max<py::ssize_t>(a.q.count(), 1)
                                  + 5 * cube * batchThreads(a.q.count(), a.num_threads);
        if (bytes > (long double)memoryLimit()) {
          throw py::value_error(
              "inverse_dynamics_second_derivatives: the results need "
              + std::to_string((double)bytes) + " bytes, over the memory limit of "
              + std::to_string(memoryLimit()) + " bytes; split the batch or raise "
              + "screwjet.set_memory_limit");
        }
        const std::vector<py::ssize_t> shape = withBatch(a.q.batch, {n, n, n});
        py::array_t<double> dq2 = emptyArray(shape);
        py::array_t<double> dv2 = emptyArray(shape);
        py::array_t<double> dqdv = emptyArray(shape);
        py::array_t<double> dmdq = emptyArray(shape);
        double* const out[4] = {dq2.mutable_data(), dv2.mutable_data(), dqdv.mutable_data(),
                                dmdq.mutable_data()};
        const py::ssize_t block = py::ssize_t(n) * n * n;
        // The workspaces come from the model's pool, as the other dynamics calls' do.
        runBatch(a.dm, DynamicsSecondOrderKey{&a.dm.model.tree()}, a.q.count(), a.num_threads,
                 (long double)block,
                 [&](DynamicsSecondOrderData& w, py::ssize_t b0, py::ssize_t b1) {
                   const InverseDynamicsSecondDerivativesData& d2 = w.second;
                   for (py::ssize_t b = b0; b < b1; ++b) {
                     computeInverseDynamicsSecondDerivatives(
                         a.dm.model, w.first, w.second, VecMap(a.q.row(b), n),
                         VecMap(a.qd.row(b), n), VecMap(a.third.row(b), n));
                     RowMap(out[0] + b * block, n * n, n) = d2.d2tau_dq2;
                     RowMap(out[1] + b * block, n * n, n) = d2.d2tau_dqd2;
                     RowMap(out[2] + b * block, n * n, n) = d2.d2tau_dq_dqd;
                     RowMap(out[3] + b * block, n * n, n) = d2.dM_dq;
                   }
                 });
        for (const auto* r : {&dq2, &dv2, &dqdv, &dmdq}) {
          requireFiniteResult(*r, "inverse_dynamics_second_derivatives",
                              {a.q.array, a.qd.array, a.third.array});
        }
        return py::make_tuple(dq2, dv2, dqdv, dmdq);
      },
      py::arg("model"), py::arg("q"), py::arg("qd"), py::arg("qdd"), py::arg("num_threads") = 1,
      R"doc(Second-order partial derivatives of the inverse dynamics, and dM / dq.

Parameters
----------
model : DynamicModel
q, qd, qdd : (n,) or (B, n) arrays (the same shape)

Returns
-------
tuple (d2tau_dq2, d2tau_dqd2, d2tau_dq_dqd, dM_dq) of (n, n, n) arrays (or (B, n, n, n)):
[i, j, k] = d^2 tau_i / dq_j dq_k, d^2 tau_i / dq'_j dq'_k, d^2 tau_i / dq_j dq'_k and
dM_ij / dq_k. d2tau_dq2 and d2tau_dqd2 are symmetric in (j, k), dM_dq in (i, j);
d2tau_dqd2 depends on q only, and the second derivatives in q'' vanish (d tau / dq'' = M).

Notes
-----
Analytic, O(n^3) (the size of the result): the first-order forms of
inverse_dynamics_derivatives differentiated once more with the bracket rules
dS_i/dq_j = [S_j, S_i] (MATH.md §7.6). Pinocchio's C++ ComputeRNEASecondOrderDerivatives
computes the same four tensors.)doc");
}

}  // namespace screwjet::python
