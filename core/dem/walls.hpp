#pragma once
// Walls that particles touch: planes, the inside of a vertical cylinder (the vessel
// wall), an elliptical head, and surfaces of any shape given by a signed-distance field
// (baffles, impeller, an STL vessel), each possibly moving: a plane with a translation
// velocity, a cylinder or a distance field turning about a vertical axis. The contact
// uses the wall's surface velocity at the contact point.
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "common/vec3.hpp"
#include "dem/distance_field.hpp"

namespace demvof::dem {

/// A ring about a vertical axis, r_min <= r <= r_max and z_lo <= z <= z_hi, that holds a
/// surface at every angle of its turn about that axis. The distance to the ring bounds
/// the distance to the surface from below, whatever the angle: the force loop skips a
/// distance-field wall for the spheres it cannot reach before the next list build.
struct SurfaceRing {
  double r_min = 0.0, r_max = 1e300, z_lo = -1e300, z_hi = 1e300;
  bool bounded() const { return r_max < 1e299 && z_lo > -1e299 && z_hi < 1e299; }
  /// A lower bound of the distance from x to the surface (<= 0 within the ring).
  double gap(const Vec3& axis, const Vec3& x) const {
    const double dx = x[0] - axis[0], dy = x[1] - axis[1], r = std::sqrt(dx * dx + dy * dy);
    return std::max({r_min - r, r - r_max, z_lo - x[2], x[2] - z_hi});
  }
};

struct Wall {
  enum class Kind { plane, cylinder, elliptical_head, distance_field } kind = Kind::plane;
  /// plane: a point on it; cylinder and distance field: a point on the (rotation) axis;
  /// elliptical head: the point of the axis at the height where the head meets the cylinder
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ(); ///< plane: unit normal into the particle side
  double radius = 0.0;         ///< cylinder or head radius (particles inside)
  double head_height = 0.0;    ///< elliptical head: depth E of the half-ellipsoid (E <= radius)
  double z_min = -1e300;       ///< cylinder: acts only above this height (where a head joins)
  Vec3 velocity = Vec3::Zero();  ///< plane translation velocity
  double omega = 0.0;            ///< cylinder or distance field: angular velocity about +z (rad/s)
  /// distance field: the surface at rotation angle 0 (positive outside the solid)
  std::shared_ptr<const DistanceField> field;
  /// distance field: a ring about the axis through `point` that holds its surface
  /// (unbounded: every sphere is checked every step)
  SurfaceRing ring;
  /// distance field: cos and sin of the current rotation angle omega t (set_time)
  double cos_angle = 1.0, sin_angle = 0.0;
  const char* name = "wall";

  /// The rotation at time t (a turning distance field moves; other kinds only carry
  /// their surface velocity).
  void set_time(double t) {
    cos_angle = std::cos(omega * t);
    sin_angle = std::sin(omega * t);
  }
};

struct WallContact {
  double gap;       ///< distance from the sphere centre to the surface (overlap = R - gap)
  Vec3 normal;      ///< unit, from the wall towards the particle
  Vec3 velocity;    ///< wall surface velocity at the contact point
};

/// A point in a distance-field wall's own frame: turned back by the wall's angle about
/// its vertical axis.
inline Vec3 field_frame(const Wall& wl, const Vec3& x) {
  const double co = wl.cos_angle, si = wl.sin_angle;
  const double dx = x[0] - wl.point[0], dy = x[1] - wl.point[1];
  return Vec3(wl.point[0] + co * dx + si * dy, wl.point[1] - si * dx + co * dy, x[2]);
}

/// Closest point of the ellipse (r/a)^2 + (w/b)^2 = 1 (r, w >= 0, b <= a) to the inside
/// point (r, w): Eberly's root of F(t) = (a r/(t + a^2))^2 + (b w/(t + b^2))^2 - 1 on
/// (-b^2, 0], found by bisection (F is monotone there).
inline void closest_on_ellipse(double a, double b, double r, double w, double& qr, double& qw) {
  if (w <= 0.0) {
    // on the join plane w = 0 the root degenerates (F has none when r is small):
    // Eberly's closed form, the point below on the ellipse or the rim
    const double r_rim = (a * a - b * b) / a;
    if (r < r_rim) {
      qr = a * a * r / (a * a - b * b);
      qw = b * std::sqrt(std::max(0.0, 1.0 - (qr / a) * (qr / a)));
    } else {
      qr = a, qw = 0.0;
    }
    return;
  }
  const auto F = [&](double t) {
    const double u = a * r / (t + a * a), v = b * w / (t + b * b);
    return u * u + v * v - 1.0;
  };
  double lo = -b * b + 1e-14 * b * b, hi = 0.0;
  for (int it = 0; it < 100 && hi - lo > 1e-16 * a * a; ++it) {
    const double mid = 0.5 * (lo + hi);
    (F(mid) > 0.0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  qr = a * a * r / (t + a * a);
  qw = b * b * w / (t + b * b);
}

/// A lower bound of the distance from a sphere's centre x to an elliptical head, for
/// screening: the head acts only on centres at or below its join (depth w >= 0), and
/// there, with rho = sqrt((r/a)^2 + (w/b)^2) < 1, the distance to the half-ellipsoid is at
/// least b (1 - rho) (the ellipsoid scaled by rho, grown by b (1 - rho), lies inside it:
/// it holds the ball of radius b <= a about its centre and is convex). Above the join it
/// returns `radius` plus the height above it, so that the sphere counts only when it can
/// reach the join in the screening's margin.
inline double head_gap_bound(const Wall& wl, const Vec3& x, double radius) {
  const double w = wl.point[2] - x[2];
  if (w < 0.0) return radius - w;
  const double dx = x[0] - wl.point[0], dy = x[1] - wl.point[1];
  const double a = wl.radius, b = wl.head_height;
  const double rho = std::sqrt((dx * dx + dy * dy) / (a * a) + (w * w) / (b * b));
  return rho < 1.0 ? b * (1.0 - rho) - 1e-9 * a : 0.0;  // (and the bisection's rounding)
}

/// wall_contact() of a plane (the force loop takes it inline: most walls are planes).
[[gnu::always_inline]] inline bool plane_contact(const Wall& wl, const Vec3& x, double reach, WallContact& c) {
  c.gap = (x - wl.point).dot(wl.normal);
  if (c.gap > reach) return false;
  c.normal = wl.normal;
  c.velocity = wl.velocity;
  return true;
}

/// Contact geometry of a sphere centred at x; false when the wall is farther than `reach`.
inline bool wall_contact(const Wall& wl, const Vec3& x, double reach, WallContact& c) {
  if (wl.kind == Wall::Kind::distance_field) {
    double dist;
    Vec3 grad;
    if (!wl.field->sample(field_frame(wl, x), dist, grad) || dist > reach) return false;
    const double gn = grad.norm();
    if (!(gn > 0.0)) return false;  // on a ridge of the distance (no direction): let it pass
    grad /= gn;
    c.gap = dist;
    // the frame's normal turned forward again
    c.normal = Vec3(wl.cos_angle * grad[0] - wl.sin_angle * grad[1], wl.sin_angle * grad[0] + wl.cos_angle * grad[1], grad[2]);
    // surface velocity omega z x (contact point - axis)
    const double px = x[0] - dist * c.normal[0] - wl.point[0], py = x[1] - dist * c.normal[1] - wl.point[1];
    c.velocity = wl.velocity + Vec3(-wl.omega * py, wl.omega * px, 0.0);
    return true;
  }
  if (wl.kind == Wall::Kind::elliptical_head) {
    const double dx = x[0] - wl.point[0], dy = x[1] - wl.point[1];
    const double r = std::sqrt(dx * dx + dy * dy), w = wl.point[2] - x[2];  // w: depth below the join
    // above the join: the cylinder's part. (Near the rim the head is vertical there, so
    // the cylinder stands for it; near the axis the head lies a depth E below. Clamping
    // such points onto the join plane once pushed a sphere sideways at 18 m/s.)
    if (w < 0.0) return false;
    const double a = wl.radius, b = wl.head_height;
    const double rr = std::min(r, a);
    double qr, qw;
    closest_on_ellipse(a, b, rr, w, qr, qw);
    const double er = rr - qr, ew = w - qw;  // from the surface point into the vessel
    const double dist = std::sqrt(er * er + ew * ew);
    if (dist > reach) return false;
    c.gap = dist;
    // inward normal: the ellipse's inner normal at (qr, qw), i.e. -(qr/a^2, qw/b^2)
    double nr = -qr / (a * a), nw = -qw / (b * b);
    const double nl = std::sqrt(nr * nr + nw * nw);
    nr /= nl;
    nw /= nl;
    const double ux = r > 1e-300 ? dx / r : 1.0, uy = r > 1e-300 ? dy / r : 0.0;
    c.normal = Vec3(nr * ux, nr * uy, -nw);  // w grows downwards
    const double s = r > 1e-300 ? qr / r : 0.0;
    c.velocity = Vec3(-wl.omega * dy * s, wl.omega * dx * s, 0.0);
    return true;
  }
  if (wl.kind == Wall::Kind::plane) return plane_contact(wl, x, reach, c);
  if (x[2] < wl.z_min) return false;  // the head below takes over
  const double dx = x[0] - wl.point[0], dy = x[1] - wl.point[1];
  const double r = std::sqrt(dx * dx + dy * dy);
  c.gap = wl.radius - r;
  if (c.gap > reach || r < 1e-300) return false;
  c.normal = Vec3(-dx / r, -dy / r, 0.0);
  // surface velocity omega z x (contact point - axis), contact point at the wall radius
  const double s = wl.radius / r;
  c.velocity = Vec3(-wl.omega * dy * s, wl.omega * dx * s, 0.0);
  return true;
}

/// Distance from x to the wall's surface on the particles' side (negative inside the
/// solid); large where the wall is far. For placing particles: clear when >= radius.
inline double wall_clearance(const Wall& wl, const Vec3& x) {
  if (wl.kind == Wall::Kind::distance_field) return wl.field->clearance(field_frame(wl, x));
  WallContact c;
  return wall_contact(wl, x, 1e300, c) ? c.gap : 1e300;
}

}  // namespace demvof::dem
