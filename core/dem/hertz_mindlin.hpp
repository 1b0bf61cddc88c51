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
  /// sqrt(S_t / S_n) = 2 sqrt(G*/E*): the tangential dashpot from the normal one, without
  /// a square root per contact (set by with_derived())
  double tangential_dashpot_ratio = 0.0;

  /// These constants with the derived ones filled in.
  PairConstants with_derived() const {
    PairConstants c = *this;
    c.tangential_dashpot_ratio = e_eff > 0.0 ? 2.0 * std::sqrt(g_eff / e_eff) : 0.0;
    return c;
  }
};

struct ContactGeometry {
  Vec3 n;          ///< unit normal from the partner to i
  double overlap;  ///< > 0
  double r_eff, m_eff, i_eff;  ///< R*, m*, effective rotational inertia
  Vec3 v_rel;      ///< velocity of i's contact point relative to the partner's
  Vec3 w_rel;      ///< angular velocity of i relative to the partner
  /// v_rel is the half-step velocity of velocity Verlet, right for the spring's
  /// displacement over the step; the dashpots take the relative velocity at the step's
  /// end, predicted with half a step of the last forces' accelerations (theory D-6a).
  Vec3 v_end;
};

struct ContactResult {
  Vec3 force;         ///< on i (the partner gets -force)
  /// n x F_t: the tangential force's moment per unit lever arm. The contact point lies
  /// R_i behind i's centre along n and R_j ahead of the partner's, so i takes
  /// -R_i n x F_t and a sphere partner -R_j n x F_t.
  Vec3 n_cross_ft;
  Vec3 torque_rolling;  ///< rolling resistance on i; the partner gets its negative
};

/// One contact, the model as written in docs/theory.md: the reference that the batch
/// kernels (contact_batch.hpp: pairs and walls, which the force loop runs) reproduce
/// without branches; tests/test_dem_contact.cpp holds them together to 1e-12. One
/// square root for the normal and tangential dashpots together, none for a sticking
/// contact's Coulomb test, and divisions only where a limit is hit.
[[gnu::always_inline]] inline ContactResult hertz_mindlin(const PairConstants& c, const ContactGeometry& g, double* hist,
                                                          double dt, double inv_dt) {
  ContactResult out;
  const Vec3& n = g.n;
  const double sqrt_rd = std::sqrt(g.r_eff * g.overlap);
  // Normal: F = 4/3 E* sqrt(R*) d^(3/2) - gamma sqrt(S_n m*) v_n, no tension.
  const double fn_el = 4.0 / 3.0 * c.e_eff * sqrt_rd * g.overlap;
  const double sn = 2.0 * c.e_eff * sqrt_rd;
  const double vn = g.v_rel.dot(n), vn_end = g.v_end.dot(n);
  const double cn = c.gamma * std::sqrt(sn * g.m_eff);
  const double fn = std::max(0.0, fn_el - cn * vn_end);

  // Tangential: Mindlin spring on the accumulated tangential displacement (kept in the
  // current tangent plane, its length preserved), dashpot gamma sqrt(S_t m*), Coulomb limit.
  Vec3 xi(hist[0], hist[1], hist[2]);
  const double xi_n = xi.dot(n);
  if (xi_n != 0.0) {
    const double len2 = xi.squaredNorm();
    xi -= xi_n * n;
    const double proj2 = xi.squaredNorm();
    if (proj2 > 0.0) xi *= std::sqrt(len2 / proj2);
  }
  const Vec3 vt = g.v_rel - vn * n, vt_end = g.v_end - vn_end * n;
  xi += vt * dt;
  const double st = 8.0 * c.g_eff * sqrt_rd;
  const double ct = c.tangential_dashpot_ratio * cn;
  Vec3 ft = -st * xi - ct * vt_end;
  const double ft_max = c.friction * fn;
  const double ft2 = ft.squaredNorm();
  if (ft2 > ft_max * ft_max) {
    ft *= ft_max / std::sqrt(ft2);
    if (st > 0.0) xi = -(1.0 / st) * (ft + ct * vt_end);  // the spring holds what friction allows
  }
  hist[0] = xi[0];
  hist[1] = xi[1];
  hist[2] = xi[2];
  out.force = fn * n + ft;
  out.n_cross_ft = n.cross(ft);
  out.torque_rolling = Vec3::Zero();

  // Rolling resistance about axes in the tangent plane (twisting excluded).
  if (c.rolling_model != RollingModel::none && c.rolling > 0.0) {
    const Vec3 wr = g.w_rel - g.w_rel.dot(n) * n;
    const double m_max = c.rolling * g.r_eff * fn_el;
    if (c.rolling_model == RollingModel::cdt) {
      const double w2 = wr.squaredNorm();
      if (w2 > 0.0) {
        // constant magnitude m_max, opposing rolling; never more than stops it in one
        // step (I* w / dt, the torque per unit w below being I* / dt)
        const double stop = g.i_eff * inv_dt;
        if (stop * stop * w2 <= m_max * m_max) out.torque_rolling = -stop * wr;
        else out.torque_rolling = -(m_max / std::sqrt(w2)) * wr;
      }
    } else {
      // EPSD (Wensrich & Katterfeld 2012; Ai et al. 2011): spring k_r = 2.25 S_n mu_r^2 R*^2
      // on the relative rotation, capped at the rolling limit, plus an optional dashpot.
      Vec3 mr(hist[3], hist[4], hist[5]);
      mr -= mr.dot(n) * n;
      const double kr = 2.25 * sn * c.rolling * c.rolling * g.r_eff * g.r_eff;
      mr -= kr * dt * wr;
      const double len2 = mr.squaredNorm();
      bool full = false;
      if (len2 > m_max * m_max) {
        mr *= m_max / std::sqrt(len2);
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
