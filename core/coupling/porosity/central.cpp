// The particle centroid method: the whole sphere in the cell that contains its centre.
#include "coupling/porosity/kernel_domain.hpp"
#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling::porosity {

extern const PorosityKernel central{
    .name = "central",
    .summary = "all of the sphere in the cell that contains its centre (the particle centroid method)",
    .check = nullptr,
    .prepare = nullptr,
    .visit = [](const Domain& D, const CellPoint& p, double, const KernelOptions&, const void*, ShareSink& emit) {
      const long c = containing_cell(D, p);
      if (!D.receives(c)) return 0;
      emit(c, 1.0);
      return 1;
    },
    .spread_squared = [](const KernelOptions&, double) { return 0.0; }};

}  // namespace demvof::coupling::porosity
