#include "geometry/particle_walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "geometry/voxelize.hpp"

namespace demvof::geometry {

namespace {
/// Distance in the plane from the origin to the segment a-b.
double origin_to_segment(const double a[2], const double b[2]) {
  const double ex = b[0] - a[0], ey = b[1] - a[1], ee = ex * ex + ey * ey;
  const double t = ee > 0.0 ? std::clamp(-(a[0] * ex + a[1] * ey) / ee, 0.0, 1.0) : 0.0;
  return std::hypot(a[0] + t * ex, a[1] + t * ey);
}

/// Distance in the plane from the origin to the triangle p (0 inside it).
double origin_to_triangle(const std::array<std::array<double, 2>, 3>& p) {
  double side[3];
  for (int e = 0; e < 3; ++e) {
    const auto& a = p[static_cast<std::size_t>(e)];
    const auto& b = p[static_cast<std::size_t>((e + 1) % 3)];
    side[e] = a[0] * b[1] - a[1] * b[0];  // the origin's side of edge a-b
  }
  const bool inside = (side[0] > 0 && side[1] > 0 && side[2] > 0) || (side[0] < 0 && side[1] < 0 && side[2] < 0);
  if (inside) return 0.0;
  double d = 1e300;
  for (int e = 0; e < 3; ++e)
    d = std::min(d, origin_to_segment(p[static_cast<std::size_t>(e)].data(), p[static_cast<std::size_t>((e + 1) % 3)].data()));
  return d;
}
}  // namespace

dem::SurfaceRing surface_ring(const Mesh& mesh, const Vec3& axis) {
  // The distance from a vertical axis is convex: over a triangle it peaks at a corner and
  // is least where the axis meets the triangle's shadow on a horizontal plane, or on its
  // rim; heights peak at corners.
  dem::SurfaceRing ring;
  ring.r_min = 1e300, ring.r_max = 0.0, ring.z_lo = 1e300, ring.z_hi = -1e300;
  for (const auto f : mesh.faces()) {
    std::array<std::array<double, 2>, 3> shadow{};
    auto h = mesh.halfedge(f);
    for (std::size_t c = 0; c < 3; ++c, h = mesh.next(h)) {
      const auto& q = mesh.point(mesh.target(h));
      shadow[c] = {q.x() - axis[0], q.y() - axis[1]};
      ring.r_max = std::max(ring.r_max, std::hypot(shadow[c][0], shadow[c][1]));
      ring.z_lo = std::min(ring.z_lo, q.z()), ring.z_hi = std::max(ring.z_hi, q.z());
    }
    ring.r_min = std::min(ring.r_min, origin_to_triangle(shadow));
  }
  if (mesh.number_of_faces() == 0) return {};
  return ring;
}

namespace {
dem::Wall field_wall(const Mesh& mesh, const ParticleWallOptions& o, const Vec3& axis, double omega, bool outside,
                     const char* name) {
  dem::Wall w;
  w.kind = dem::Wall::Kind::distance_field;
  w.field = std::make_shared<const dem::DistanceField>(particle_distance_field(mesh, o.spacing, o.band, outside));
  w.point = axis;
  w.ring = surface_ring(mesh, axis);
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
