// SPDX-License-Identifier: BSD-3-Clause
// The dense form of every compact result (ScrewDerivatives, FkDerivatives,
// MassMatrixDerivatives, jacobian_derivative, mass_matrix_derivatives): its shape and size
// check, then the C++ DenseExporter (algorithm/dense.hpp) over each batch item.
#pragma once

#include <vector>

#include "common.hpp"

namespace screwjet::python {

/// What a dense tensor is made of: `batch` items (-1: no batch axis) of a compact block of
/// `block` rows (the leading dense axes: (6,), (4, 4), (n, n)) and the pattern's columns.
struct DenseRequest {
  py::ssize_t batch;
  std::vector<py::ssize_t> block;
  const CompactPattern& pattern;
  /// Where the compact form is, for the message of a refused size ("screw_derivatives(...)
  /// .values with .index").
  const char* compact_form;
};

/// The shape (B?, *block, n, ..., n) after checking its size against `limit`, before
/// anything is allocated (ValueError naming the shape, the bytes and the compact form).
std::vector<py::ssize_t> denseShape(const DenseRequest& request, std::size_t limit);

/// Writes the dense tensor of every batch item of the compact `values` (row-major items of
/// rows x columns scalars) into out, with the GIL released and Ctrl-C honoured.
void exportDense(const DenseExporter& exporter,
                 const double* values,
                 py::ssize_t rows,
                 py::ssize_t count,
                 double* out);

/// A new dense array of the compact `values` (the request's batch and block): denseShape
/// against max_bytes (None: the memory limit), then exportDense.
py::array_t<double> denseArray(const DenseRequest& request,
                               const DenseExporter& exporter,
                               const py::array_t<double>& values,
                               const py::object& max_bytes);

}  // namespace screwjet::python
