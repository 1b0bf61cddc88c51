// build_weights with the kernel of the options, and the deposits that use its weights.
#include "coupling/porosity_kernel.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "common/error.hpp"
#include "coupling/porosity/kernel_domain.hpp"

namespace demvof::coupling {

namespace {

void check_inputs(const Grid& g, const KernelOptions& o, const double* x, const double* radius, std::size_t n) {
  if (o.model == nullptr) throw std::invalid_argument("porosity kernel: no model");
  if (o.model->check != nullptr) o.model->check(o);
  if (o.fluid_cells && o.fluid_cells->size() != g.padded_size())
    throw std::invalid_argument("porosity kernel: fluid_cells mask does not match the padded grid");
  if (n > 0 && (x == nullptr || radius == nullptr))
    throw std::invalid_argument("porosity kernel: null particle arrays");
  // One cheap serial scan, so that no NaN reaches the index arithmetic in the parallel loops.
  for (std::size_t p = 0; p < n; ++p) {
    const bool ok = std::isfinite(x[3 * p]) && std::isfinite(x[3 * p + 1]) && std::isfinite(x[3 * p + 2]) &&
                    std::isfinite(radius[p]) && radius[p] >= 0.0;
    if (!ok)
      throw NumericalError("porosity kernel: particle " + std::to_string(p) + " has a non-finite position or radius");
  }
}

}  // namespace

void build_weights(const Grid& g, const KernelOptions& o, const double* x, const double* radius, std::size_t n,
                   KernelWeights& out) {
  check_inputs(g, o, x, radius, n);
  const porosity::Domain D{g, o.fluid_cells ? o.fluid_cells->data() : nullptr, g.cells(),
                 {g.boundary(0) == BoundaryKind::periodic, g.boundary(1) == BoundaryKind::periodic,
                  g.boundary(2) == BoundaryKind::periodic}};
  const PorosityKernel& kernel = *o.model;
  const std::shared_ptr<const void> tables = kernel.prepare ? kernel.prepare(o) : nullptr;
  // one particle's raw shares into `sink`, the nearest receiving cell when the kernel has none
  auto visit = [&](long p, porosity::ShareSink& sink) {
    const porosity::CellPoint c = porosity::to_cell_units(D, x + 3 * p);
    if (kernel.visit(D, c, radius[p] / g.h(), o, tables.get(), sink) == 0)
      sink(porosity::nearest_receiving_cell(D, c), 1.0);
  };
  const long np = static_cast<long>(n);
  out.start.resize(n + 1);
  out.start[0] = 0;

  // Pass 1: entries per particle, then offsets.
#pragma omp parallel for schedule(static) if (np > 2000)
  for (long p = 0; p < np; ++p) {
    porosity::ShareSink counter;
    visit(p, counter);
    out.start[p + 1] = counter.count;
  }
  for (std::size_t p = 0; p < n; ++p) out.start[p + 1] += out.start[p];
  out.cell.resize(out.start[n]);
  out.weight.resize(out.start[n]);

  // Pass 2: fill each particle's row and normalise it to sum 1.
#pragma omp parallel for schedule(static) if (np > 2000)
  for (long p = 0; p < np; ++p) {
    const std::size_t b = out.start[p], e = out.start[p + 1];
    porosity::ShareSink filler{out.cell.data() + b, out.weight.data() + b, 0};
    visit(p, filler);
    assert(b + filler.count == e && "count and fill passes disagree");
    double sum = 0.0;
    for (std::size_t q = b; q < e; ++q) sum += out.weight[q];
    for (std::size_t q = b; q < e; ++q) out.weight[q] /= sum;
  }
}

namespace {
void check_deposit(const Grid& g, const KernelWeights& w, std::size_t n, std::size_t field_size) {
  if (w.start.size() != n + 1)
    throw std::invalid_argument("deposit: weights were built for a different particle count");
  if (field_size != g.padded_size()) throw std::invalid_argument("deposit: field does not match the padded grid");
}
}  // namespace

// Serial on purpose: scattered += from neighbouring particles would race, and at
// 50k particles x 33 cells the serial loop is a few milliseconds (docs/theory.md).
void deposit_volume(const Grid& g, const KernelWeights& w, const double* radius, std::size_t n,
                    std::vector<double>& solid) {
  check_deposit(g, w, n, solid.size());
  const double inv_cell = 1.0 / g.cell_volume();
  for (std::size_t p = 0; p < n; ++p) {
    const double share = 4.0 / 3.0 * std::numbers::pi * radius[p] * radius[p] * radius[p] * inv_cell;
    for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) solid[w.cell[q]] += w.weight[q] * share;
  }
}

void deposit_vector(const Grid& g, const KernelWeights& w, const double* f, std::size_t n,
                    std::array<std::vector<double>, 3>& out) {
  for (const auto& o : out) check_deposit(g, w, n, o.size());
  const double inv_cell = 1.0 / g.cell_volume();
  double* ox = out[0].data();
  double* oy = out[1].data();
  double* oz = out[2].data();
  for (std::size_t p = 0; p < n; ++p) {
    const double fx = f[3 * p] * inv_cell, fy = f[3 * p + 1] * inv_cell, fz = f[3 * p + 2] * inv_cell;
    for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) {
      const long c = w.cell[q];
      const double wq = w.weight[q];
      ox[c] += wq * fx;
      oy[c] += wq * fy;
      oz[c] += wq * fz;
    }
  }
}

}  // namespace demvof::coupling
