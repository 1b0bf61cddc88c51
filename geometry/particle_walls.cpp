#include "geometry/particle_walls.hpp"

#include <memory>

#include "geometry/voxelize.hpp"

namespace demvof::geometry {

namespace {
dem::Wall field_wall(const Mesh& mesh, const ParticleWallOptions& o, const Vec3& axis, double omega, bool outside,
                     const char* name) {
  dem::Wall w;
  w.kind = dem::Wall::Kind::distance_field;
  w.field = std::make_shared<const dem::DistanceField>(particle_distance_field(mesh, o.spacing, o.band, outside));
  w.point = axis;
  w.omega = omega;
  w.name = name;
  return w;
}
}  // namespace

std::vector<dem::Wall> tank_particle_walls(const TankParts& parts, const ParticleWallOptions& o) {
  std::vector<dem::Wall> walls;
  const VesselSpec& v = parts.vessel;
  const Vec3 axis = v.bottom_centre;
  if (parts.vessel_from_stl) {
    walls.push_back(field_wall(parts.interior, o, axis, o.vessel_omega, true, "vessel"));
  } else {
    // the smooth vessel the polygonal mesh approximates: exact distances, no facets
    dem::Wall c;
    c.kind = dem::Wall::Kind::cylinder;
    c.point = axis;
    c.radius = 0.5 * v.diameter;
    c.omega = o.vessel_omega;
    c.name = "vessel";
    if (v.elliptical) {
      dem::Wall h = c;
      h.kind = dem::Wall::Kind::elliptical_head;
      h.head_height = v.head_height;
      h.point[2] = axis[2] + v.head_height;
      h.name = "head";
      c.z_min = h.point[2];
      walls.push_back(h);
    } else {
      dem::Wall floor;
      floor.point = axis;
      floor.normal = Vec3::UnitZ();
      floor.name = "floor";
      walls.push_back(floor);
    }
    walls.push_back(c);
  }
  if (parts.has_baffles) walls.push_back(field_wall(parts.baffle_mesh, o, axis, 0.0, false, "baffles"));
  if (parts.has_impeller) {
    walls.push_back(field_wall(parts.impeller_mesh, o, axis, o.impeller_omega, false, "impeller"));
    if (parts.has_shaft) walls.push_back(field_wall(parts.shaft_mesh, o, axis, o.impeller_omega, false, "shaft"));
  }
  return walls;
}

}  // namespace demvof::geometry
