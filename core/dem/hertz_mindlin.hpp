#pragma once
// The Hertz-Mindlin (no-slip) contact force between a sphere i and a partner (another
// sphere or a wall), with damping that reproduces the input restitution exactly, a
// Coulomb-limited tangential spring with history, and rolling resistance (constant
// directional torque or elastic-plastic spring). docs/theory.md, "DEM contact model".
#include <algorithm>
#include <cmath>

#include "common/vec3.hpp"

namespace demvof::dem {

enum class RollingModel { none, cdt, epsd };

/// Pair constants, computed once per interaction type.
struct PairConstants {
  double e_eff = 0.0;      ///< E*
  double g_eff = 0.0;      ///< G*
  double gamma = 0.0;      ///< damping for the restitution (normal and tangential)
  double friction = 0.0;   ///< mu_s
  double rolling = 0.0;    ///< mu_r
  RollingModel rolling_model = RollingModel::none;
  double rolling_damping = 0.0;  ///< EPSD viscous ratio eta_r (0: EPSD2 without dashpot)
};

struct ContactGeometry {
  Vec3 n;          ///< unit normal from the partner to i
  double overlap;  ///< > 0
  double r_eff, m_eff, i_eff;  ///< R*, m*, effective rotational inertia
  double r_i;                  ///< radius of i (lever arm to the contact point)
  Vec3 v_rel;      ///< velocity of i's contact point relative to the partner's
  Vec3 w_rel;      ///< angular velocity of i relative to the partner
  /// v_rel is the half-step velocity of velocity Verlet, right for the spring's
  /// displacement over the step; the dashpots need the velocity at the step's end, which
  /// is v_rel plus this prediction (half a step of the last forces' accelerations).
  Vec3 dv_end = Vec3::Zero();
};

struct ContactResult {
  Vec3 force;              ///< on i (the partner gets -force)
  Vec3 torque_tangential;  ///< on i from the tangential force; the partner gets (R_j/R_i) of it
  Vec3 torque_rolling;     ///< rolling resistance on i; the partner gets its negative
};

inline ContactResult hertz_mindlin(const PairConstants& c, const ContactGeometry& g, double* hist, double dt) {
  ContactResult out;
  const Vec3& n = g.n;
  const double sqrt_rd = std::sqrt(g.r_eff * g.overlap);
  // Normal: F = 4/3 E* sqrt(R*) d^(3/2) - gamma sqrt(S_n m*) v_n, no tension.
  const double fn_el = 4.0 / 3.0 * c.e_eff * sqrt_rd * g.overlap;
  const double sn = 2.0 * c.e_eff * sqrt_rd;
  const Vec3 v_end = g.v_rel + g.dv_end;
  const double vn = g.v_rel.dot(n), vn_end = v_end.dot(n);
  const double fn = std::max(0.0, fn_el - c.gamma * std::sqrt(sn * g.m_eff) * vn_end);

  // Tangential: Mindlin spring on the accumulated tangential displacement (kept in the
  // current tangent plane, its length preserved), dashpot, Coulomb limit.
  Vec3 xi(hist[0], hist[1], hist[2]);
  const double xi_len = xi.norm();
  xi -= xi.dot(n) * n;
  const double xi_new = xi.norm();
  if (xi_new > 0.0) xi *= xi_len / xi_new;
  const Vec3 vt = g.v_rel - vn * n, vt_end = v_end - vn_end * n;
  xi += vt * dt;
  const double st = 8.0 * c.g_eff * sqrt_rd;
  const double ct = c.gamma * std::sqrt(st * g.m_eff);
  Vec3 ft = -st * xi - ct * vt_end;
  const double ft_max = c.friction * fn;
  const double ft_len = ft.norm();
  if (ft_len > ft_max) {
    ft *= ft_max / ft_len;
    if (st > 0.0) xi = -(ft + ct * vt_end) / st;  // the spring holds what friction allows
  }
  hist[0] = xi[0];
  hist[1] = xi[1];
  hist[2] = xi[2];
  out.force = fn * n + ft;
  out.torque_tangential = (-g.r_i * n).cross(ft);
  out.torque_rolling = Vec3::Zero();

  // Rolling resistance about axes in the tangent plane (twisting excluded).
  if (c.rolling_model != RollingModel::none && c.rolling > 0.0) {
    const Vec3 wr = g.w_rel - g.w_rel.dot(n) * n;
    const double m_max = c.rolling * g.r_eff * fn_el;
    if (c.rolling_model == RollingModel::cdt) {
      const double w = wr.norm();
      if (w > 0.0) {
        // constant magnitude, opposing rolling; never more than stops it in one step
        const double m = std::min(m_max, g.i_eff * w / dt);
        out.torque_rolling = -(m / w) * wr;
      }
    } else {
      // EPSD (Wensrich & Katterfeld 2012; Ai et al. 2011): spring k_r = 2.25 S_n mu_r^2 R*^2
      // on the relative rotation, capped at the rolling limit, plus an optional dashpot.
      Vec3 mr(hist[3], hist[4], hist[5]);
      mr -= mr.dot(n) * n;
      const double kr = 2.25 * sn * c.rolling * c.rolling * g.r_eff * g.r_eff;
      mr -= kr * dt * wr;
      const double len = mr.norm();
      bool full = false;
      if (len > m_max) {
        mr *= m_max / len;
        full = true;
      }
      hist[3] = mr[0];
      hist[4] = mr[1];
      hist[5] = mr[2];
      Vec3 m = mr;
      if (!full && c.rolling_damping > 0.0) m -= c.rolling_damping * 2.0 * std::sqrt(g.i_eff * kr) * wr;
      out.torque_rolling = m;
    }
  }
  return out;
}

}  // namespace demvof::dem
