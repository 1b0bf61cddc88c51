// The porosity-kernel registry: the kernels listed in porosity_kernels.def, by name.
#include <array>
#include <stdexcept>

#include "coupling/porosity_kernel.hpp"

namespace demvof::coupling {

namespace porosity {
#define DEMVOF_POROSITY_KERNEL(id) extern const PorosityKernel id;
#include "coupling/porosity_kernels.def"
#undef DEMVOF_POROSITY_KERNEL
}  // namespace porosity

namespace {
const std::array kKernels = {
#define DEMVOF_POROSITY_KERNEL(id) &porosity::id,
#include "coupling/porosity_kernels.def"
#undef DEMVOF_POROSITY_KERNEL
};
}  // namespace

std::span<const PorosityKernel* const> porosity_kernels() { return kKernels; }

const PorosityKernel& find_porosity_kernel(std::string_view name) {
  for (const PorosityKernel* k : kKernels)
    if (k->name == name) return *k;
  throw std::invalid_argument("unknown porosity model '" + std::string(name) + "' (choices: " + porosity_kernel_names() +
                              ")");
}

std::string porosity_kernel_names() {
  std::string names;
  for (const PorosityKernel* k : kKernels) names += (names.empty() ? "" : ", ") + std::string(k->name);
  return names;
}

}  // namespace demvof::coupling
