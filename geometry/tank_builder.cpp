#include "geometry/tank_builder.hpp"

#include <CGAL/bounding_box.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/error.hpp"
#include "geometry/stl_mesh.hpp"

namespace demvof::geometry {

namespace {

/// The mesh in the STL file named by `key`; a relative path is relative to the case file.
/// A bad file is reported against the key, with the file's own message.
Mesh read_case_stl(const CaseParameters& p, const std::string& key) {
  const std::string path = p.existing_file(key);
  try {
    return read_stl_mesh(path, p.real("geometry.stl_scale"));
  } catch (const InputError& e) {
    p.fail(key, e.what());
  }
}

/// Vessel sizes of an STL vessel: axis through bottom_center (or the bounding box's centre),
/// lowest point, diameter and height of the bounding box.
void measure_stl_vessel(const CaseParameters& p, TankParts& t) {
  const auto bb = CGAL::bounding_box(t.interior.points().begin(), t.interior.points().end());
  t.vessel.bottom_centre = p.has("geometry.bottom_center")
                               ? p.vec3("geometry.bottom_center")
                               : Vec3(0.5 * (bb.xmin() + bb.xmax()), 0.5 * (bb.ymin() + bb.ymax()), bb.zmin());
  t.vessel.diameter = std::max(bb.xmax() - bb.xmin(), bb.ymax() - bb.ymin());
  t.vessel.height = bb.zmax() - t.vessel.bottom_centre[2];
  t.vessel.elliptical = false;
}

/// Twice the largest distance of the mesh's vertices from the vessel axis.
double diameter_about_axis(const Mesh& m, const Vec3& axis) {
  double r2 = 0.0;
  for (const auto& q : m.points()) r2 = std::max(r2, (q.x() - axis[0]) * (q.x() - axis[0]) + (q.y() - axis[1]) * (q.y() - axis[1]));
  return 2.0 * std::sqrt(r2);
}

}  // namespace

double signed_speed(const CaseParameters& p, const char* speed_key) {
  const double n = p.real(speed_key);
  return p.string("geometry.rotation") == "anticlockwise" ? n : -n;
}

TankParts build_tank(const CaseParameters& p, const Grid& g) {
  TankParts t;
  t.vessel.diameter = p.real("geometry.diameter");
  t.vessel.height = p.real("geometry.height");
  t.vessel.elliptical = p.string("geometry.vessel") == "elliptical";
  t.vessel.head_height = p.real("geometry.head_height");
  if (p.has("geometry.bottom_center")) {
    t.vessel.bottom_centre = p.vec3("geometry.bottom_center");
  } else {
    const Vec3 o = g.origin(), L = g.extent();
    t.vessel.bottom_centre = Vec3(o[0] + 0.5 * L[0], o[1] + 0.5 * L[1], o[2]);
  }
  t.vessel.segments = static_cast<int>(p.integer("geometry.segments"));
  if (p.string("geometry.vessel") == "stl") {
    t.interior = read_case_stl(p, "geometry.vessel_stl");
    t.vessel_from_stl = true;
    measure_stl_vessel(p, t);
  } else {
    t.interior = make_vessel_interior(t.vessel);
  }
  t.level_z = t.vessel.bottom_centre[2] + p.real("geometry.level");

  t.has_baffles = p.integer("geometry.baffles") > 0;
  if (t.has_baffles) {
    t.baffles.count = static_cast<int>(p.integer("geometry.baffles"));
    t.baffles.width = p.real("geometry.baffle_width");
    t.baffles.thickness = p.real("geometry.baffle_thickness");
    t.baffles.wall_gap = p.real("geometry.baffle_gap");
    t.baffle_mesh = make_baffles(t.baffles, t.vessel);
  }
  t.has_impeller = p.string("geometry.impeller") != "none";
  if (p.string("geometry.impeller") == "stl") {
    t.impeller_mesh = read_case_stl(p, "geometry.impeller_stl");
    // the power number needs D: the case's, else the swept diameter of the mesh
    t.impeller.diameter = p.origin("geometry.impeller_diameter").from_default
                              ? diameter_about_axis(t.impeller_mesh, t.vessel.bottom_centre)
                              : p.real("geometry.impeller_diameter");
    t.impeller.shaft_diameter = 0.0;  // the mesh carries its own shaft, if any
    t.impeller.anticlockwise = p.string("geometry.rotation") == "anticlockwise";
  } else if (t.has_impeller) {
    const double D = p.real("geometry.impeller_diameter");
    t.impeller = p.string("geometry.impeller") == "rushton" ? rushton_turbine(D) : ImpellerSpec{};
    t.impeller.diameter = D;
    if (t.impeller.type == ImpellerSpec::rushton) t.impeller.blade_height = D / 5.0;
    // a Rushton turbine keeps its six blades unless the case says otherwise
    if (t.impeller.type != ImpellerSpec::rushton || !p.origin("geometry.blades").from_default)
      t.impeller.blades = static_cast<int>(p.integer("geometry.blades"));
    if (t.impeller.type != ImpellerSpec::rushton || !p.origin("geometry.blade_height").from_default)
      t.impeller.blade_height = p.real("geometry.blade_height");
    t.impeller.thickness = p.real("geometry.blade_thickness");
    t.impeller.pitch_deg = p.real("geometry.pitch");
    t.impeller.clearance = p.real("geometry.clearance");
    t.impeller.down_pumping = p.string("geometry.pumping") == "down";
    t.impeller.anticlockwise = p.string("geometry.rotation") == "anticlockwise";
    t.impeller_mesh = make_impeller(t.impeller, t.vessel);
    t.shaft_mesh = make_shaft(t.impeller, t.vessel);
    t.has_shaft = true;
  }
  return t;
}

VoxelFractions voxelize_tank(const TankParts& t, const Grid& g, int subsamples, bool with_impeller) {
  VoxelOptions o;
  o.subsamples = subsamples;
  o.seal_centre_line = true;  // a 2 mm blade or baffle on 4 mm cells must not leak
  VoxelFractions f = voxelize_outside(t.interior, g, o);
  if (t.has_baffles) accumulate(f, voxelize(t.baffle_mesh, g, o));
  if (t.has_impeller && with_impeller) {
    accumulate(f, voxelize(t.impeller_mesh, g, o));
    if (t.has_shaft) accumulate(f, voxelize(t.shaft_mesh, g, o));
  }
  return f;
}

std::string describe(const TankParts& t) {
  std::ostringstream s;
  s << (t.vessel_from_stl ? "STL" : t.vessel.elliptical ? "elliptical-head" : "flat-bottomed") << " vessel "
    << (t.vessel_from_stl ? "width " : "T = ") << t.vessel.diameter << " m";
  if (t.has_baffles) s << ", " << t.baffles.count << " baffles";
  if (t.has_impeller)
    s << ", " << (t.has_shaft ? (t.impeller.type == ImpellerSpec::rushton ? "Rushton turbine" : "pitched-blade turbine") : "STL impeller") << " D = "
      << t.impeller.diameter << " m";
  return s.str();
}

}  // namespace demvof::geometry
