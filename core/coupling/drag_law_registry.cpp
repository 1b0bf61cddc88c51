// The drag-law registry: the laws listed in drag_laws.def, looked up by name.
#include <array>
#include <stdexcept>

#include "coupling/drag_law.hpp"

namespace demvof::coupling {

namespace drag {
#define DEMVOF_DRAG_LAW(id) extern const DragLaw id;
#include "coupling/drag_laws.def"
#undef DEMVOF_DRAG_LAW
}  // namespace drag

namespace {
const std::array kLaws = {
#define DEMVOF_DRAG_LAW(id) &drag::id,
#include "coupling/drag_laws.def"
#undef DEMVOF_DRAG_LAW
};
}  // namespace

std::span<const DragLaw* const> drag_laws() { return kLaws; }

const DragLaw& find_drag_law(std::string_view name) {
  for (const DragLaw* law : kLaws)
    if (law->name == name) return *law;
  throw std::invalid_argument("unknown drag model '" + std::string(name) + "' (choose one of: " + drag_law_names() + ")");
}

std::string drag_law_names() {
  std::string names;
  for (const DragLaw* law : kLaws) names += (names.empty() ? "" : ", ") + std::string(law->name);
  return names;
}

}  // namespace demvof::coupling
