// SPDX-License-Identifier: BSD-3-Clause
// Dense tensors of the compact results (see dense_export.hpp).
#include "dense_export.hpp"

#include <sstream>

#include "counts.hpp"

namespace screwjet::python {

namespace {

std::string shapeText(const std::vector<py::ssize_t>& shape) {
  std::ostringstream os;
  os << "(";
  for (std::size_t k = 0; k < shape.size(); ++k) os << (k ? ", " : "") << shape[k];
  os << ")";
  return os.str();
}

}  // namespace

std::vector<py::ssize_t> denseShape(const DenseRequest& request, std::size_t limit) {
  const CompactPattern& p = request.pattern;
  std::vector<py::ssize_t> shape;
  shape.reserve(request.block.size() + std::size_t(p.axes()) + 1);
  if (request.batch >= 0) shape.push_back(request.batch);
  long double bytes = sizeof(double);
  for (py::ssize_t d : request.block) {
    shape.push_back(d);
    bytes *= (long double)d;
  }
  bytes *= (long double)p.sliceScalars();
  if (request.batch >= 0) bytes *= (long double)std::max<py::ssize_t>(request.batch, 1);
  for (int k = 0; k < p.axes(); ++k) shape.push_back(p.n);
  if (bytes > (long double)limit) {
    long double columns = 1;  // C(active + v - 1, v) multisets, or the joint-screw entries
    for (int k = 1; k <= p.order; ++k) columns = columns * (long double)(p.active + k - 1) / k;
    if (p.kind == CompactPattern::Kind::ScrewEntries) {
      columns = approximateEntryCount(p.active, p.order, p.frame);
    }
    std::ostringstream os;
    os << "the dense order-" << p.order << " tensor " << shapeText(shape) << " needs " << bytes
       << " bytes, over the limit of " << limit
       << " bytes (max_bytes= or screwjet.set_memory_limit); the compact form "
       << request.compact_form << " holds the same information in " << columns << " columns";
    throw py::value_error(os.str());
  }
  return shape;
}

void exportDense(const DenseExporter& exporter,
                 const double* values,
                 py::ssize_t rows,
                 py::ssize_t count,
                 double* out) {
  const std::size_t columns = std::size_t(exporter.pattern().columns());
  const std::size_t per_in = std::size_t(rows) * columns;
  const std::size_t per_out = exporter.denseScalars(rows);
  // A poll (Ctrl-C) about every 2 MB written; a large tensor polls within the export too.
  const py::ssize_t poll_every = py::ssize_t(
      std::max<std::size_t>(1, (std::size_t(1) << 18) / std::max<std::size_t>(per_out, 1)));
  runInterruptible([&] {
    for (py::ssize_t b = 0; b < count; ++b) {
      if (b % poll_every == poll_every - 1) CancelScope::poll();
      exporter.write(values + per_in * std::size_t(b), rows, out + per_out * std::size_t(b));
    }
  });
}

py::array_t<double> denseArray(const DenseRequest& request,
                               const DenseExporter& exporter,
                               const py::array_t<double>& values,
                               const py::object& max_bytes) {
  const std::size_t limit = parseMaxBytes(max_bytes);
  py::array_t<double> out = emptyArray(denseShape(request, limit), limit);
  py::ssize_t rows = 1;
  for (py::ssize_t d : request.block) rows *= d;
  exportDense(exporter, values.data(), rows, request.batch >= 0 ? request.batch : 1,
              out.mutable_data());
  return out;
}

}  // namespace screwjet::python
