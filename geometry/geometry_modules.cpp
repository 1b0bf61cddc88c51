#include "geometry/geometry_modules.hpp"

#include <memory>

#include "geometry/rotating_impeller.hpp"
#include "geometry/tank_geometry_module.hpp"

namespace demvof::geometry {

void add_geometry_modules(Simulation& sim, const CaseParameters& p) {
  if (p.string("geometry.vessel") == "none") return;
  sim.add_module(std::make_unique<TankGeometry>(p));
  if (p.string("geometry.impeller") != "none" && p.real("geometry.speed") > 0.0)
    sim.add_module(std::make_unique<RotatingImpeller>(p));
}

}  // namespace demvof::geometry
