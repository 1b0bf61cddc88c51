#pragma once
// Sphere-sphere contacts in batches: the force loop gathers the inputs of up to kSize
// contacts into plain arrays, one loop over them evaluates Hertz-Mindlin for all
// (vectorised: several contacts per instruction, so the square roots and divisions of
// one contact no longer wait for each other), and the loop scatters the results. The
// model is the one of hertz_mindlin() (hertz_mindlin.hpp, docs/theory.md "DEM contact
// model"), written without branches; tests/test_dem_contact.cpp holds the two together.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "dem/hertz_mindlin.hpp"

namespace demvof::dem {

struct PairBatch {
  static constexpr int kSize = 32;
  int count = 0;
  // inputs (i: the list row's sphere; j: its partner)
  alignas(64) double rx[kSize], ry[kSize], rz[kSize];  ///< x_i - x_j (nearest image)
  alignas(64) double ri[kSize], rj[kSize], mi[kSize], mj[kSize], ii[kSize], ij[kSize];
  alignas(64) double dvx[kSize], dvy[kSize], dvz[kSize];  ///< v_i - v_j, half step
  alignas(64) double dex[kSize], dey[kSize], dez[kSize];  ///< the same at the step's end (D-6a)
  alignas(64) double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];  ///< spins
  alignas(64) double eix[kSize], eiy[kSize], eiz[kSize], ejx[kSize], ejy[kSize], ejz[kSize];  ///< at the end
  // pair constants of each contact's types
  alignas(64) double e_eff[kSize], g_eff[kSize], gamma[kSize], friction[kSize], rolling[kSize];
  alignas(64) double dashpot_ratio[kSize], rolling_damping[kSize];
  // history in and out: tangential displacement, rolling spring (EPSD)
  alignas(64) double hx[kSize], hy[kSize], hz[kSize], mrx[kSize], mry[kSize], mrz[kSize];
  // outputs: force on i, n x F_t, rolling torque on i, overlap
  alignas(64) double fx[kSize], fy[kSize], fz[kSize], cx[kSize], cy[kSize], cz[kSize];
  alignas(64) double tx[kSize], ty[kSize], tz[kSize], overlap[kSize];
  std::size_t slot_i[kSize], slot_j[kSize];
  double* history[kSize];

  bool full() const { return count == kSize; }
  /// Append the constants of one contact (the rest is written by the caller at `count`).
  void set_constants(int b, const PairConstants& c) {
    e_eff[b] = c.e_eff, g_eff[b] = c.g_eff, gamma[b] = c.gamma, friction[b] = c.friction;
    rolling[b] = c.rolling, dashpot_ratio[b] = c.tangential_dashpot_ratio, rolling_damping[b] = c.rolling_damping;
  }
};

/// Evaluate every contact of the batch (overlap > 0 for each: the caller filtered them).
template <RollingModel Model>
[[gnu::always_inline]] inline void hertz_mindlin_batch(PairBatch& p, double dt, double inv_dt) {
  const int count = p.count;
#pragma omp simd
  for (int b = 0; b < count; ++b) {
    const double d2 = p.rx[b] * p.rx[b] + p.ry[b] * p.ry[b] + p.rz[b] * p.rz[b];
    const double d = std::sqrt(d2), inv_d = 1.0 / d;
    const double nx = p.rx[b] * inv_d, ny = p.ry[b] * inv_d, nz = p.rz[b] * inv_d;
    const double ri = p.ri[b], rj = p.rj[b];
    const double overlap = ri + rj - d;
    const double r_eff = ri * rj / (ri + rj), m_eff = p.mi[b] * p.mj[b] / (p.mi[b] + p.mj[b]);
    const double i_eff = p.ii[b] * p.ij[b] / (p.ii[b] + p.ij[b]);
    // contact-point velocity of i relative to j: dv + w_i x (-R_i n) - w_j x (R_j n)
    const double vx = p.dvx[b] - ri * (p.wiy[b] * nz - p.wiz[b] * ny) - rj * (p.wjy[b] * nz - p.wjz[b] * ny);
    const double vy = p.dvy[b] - ri * (p.wiz[b] * nx - p.wix[b] * nz) - rj * (p.wjz[b] * nx - p.wjx[b] * nz);
    const double vz = p.dvz[b] - ri * (p.wix[b] * ny - p.wiy[b] * nx) - rj * (p.wjx[b] * ny - p.wjy[b] * nx);
    const double ex = p.dex[b] - ri * (p.eiy[b] * nz - p.eiz[b] * ny) - rj * (p.ejy[b] * nz - p.ejz[b] * ny);
    const double ey = p.dey[b] - ri * (p.eiz[b] * nx - p.eix[b] * nz) - rj * (p.ejz[b] * nx - p.ejx[b] * nz);
    const double ez = p.dez[b] - ri * (p.eix[b] * ny - p.eiy[b] * nx) - rj * (p.ejx[b] * ny - p.ejy[b] * nx);

    // normal: Hertz spring and the restitution's dashpot, no tension
    const double sqrt_rd = std::sqrt(r_eff * overlap);
    const double fn_el = 4.0 / 3.0 * p.e_eff[b] * sqrt_rd * overlap;
    const double sn = 2.0 * p.e_eff[b] * sqrt_rd;
    const double vn = vx * nx + vy * ny + vz * nz, vn_end = ex * nx + ey * ny + ez * nz;
    const double cn = p.gamma[b] * std::sqrt(sn * m_eff);
    const double fn = std::max(0.0, fn_el - cn * vn_end);

    // tangential spring: into the current tangent plane, its length kept
    double hx = p.hx[b], hy = p.hy[b], hz = p.hz[b];
    const double hn = hx * nx + hy * ny + hz * nz;
    const double len2 = hx * hx + hy * hy + hz * hz;
    hx -= hn * nx, hy -= hn * ny, hz -= hn * nz;
    const double proj2 = hx * hx + hy * hy + hz * hz;
    const double keep = ((hn != 0.0) & (proj2 > 0.0)) ? std::sqrt(len2 / proj2) : 1.0;
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    const double etx = ex - vn_end * nx, ety = ey - vn_end * ny, etz = ez - vn_end * nz;
    hx = hx * keep + vtx * dt, hy = hy * keep + vty * dt, hz = hz * keep + vtz * dt;
    const double st = 8.0 * p.g_eff[b] * sqrt_rd;
    const double ct = p.dashpot_ratio[b] * cn;
    double ftx = -st * hx - ct * etx, fty = -st * hy - ct * ety, ftz = -st * hz - ct * etz;
    const double ft_max = p.friction[b] * fn;
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const bool slide = ft2 > ft_max * ft_max;
    const double scale = slide ? ft_max / std::sqrt(ft2) : 1.0;
    ftx *= scale, fty *= scale, ftz *= scale;
    // sliding: the spring holds what friction allows
    const bool hold = slide & (st > 0.0);
    const double inv_st = 1.0 / st;
    p.hx[b] = hold ? -(ftx + ct * etx) * inv_st : hx;
    p.hy[b] = hold ? -(fty + ct * ety) * inv_st : hy;
    p.hz[b] = hold ? -(ftz + ct * etz) * inv_st : hz;
    p.fx[b] = fn * nx + ftx, p.fy[b] = fn * ny + fty, p.fz[b] = fn * nz + ftz;
    p.cx[b] = ny * ftz - nz * fty, p.cy[b] = nz * ftx - nx * ftz, p.cz[b] = nx * fty - ny * ftx;
    p.overlap[b] = overlap;

    // rolling resistance about axes in the tangent plane
    double tx = 0.0, ty = 0.0, tz = 0.0;
    if constexpr (Model != RollingModel::none) {
      const double wx = p.wix[b] - p.wjx[b], wy = p.wiy[b] - p.wjy[b], wz = p.wiz[b] - p.wjz[b];
      const double wn = wx * nx + wy * ny + wz * nz;
      const double wrx = wx - wn * nx, wry = wy - wn * ny, wrz = wz - wn * nz;
      const double m_max = p.rolling[b] * r_eff * fn_el;
      if constexpr (Model == RollingModel::cdt) {
        // constant magnitude, opposing rolling; never more than stops it in one step
        const double w2 = wrx * wrx + wry * wry + wrz * wrz;
        const double stop = i_eff * inv_dt;
        const double k = stop * stop * w2 <= m_max * m_max ? stop : m_max / std::sqrt(w2);
        tx = -k * wrx, ty = -k * wry, tz = -k * wrz;
      } else {
        // EPSD: spring on the relative rotation, capped at the limit, optional dashpot
        double mx = p.mrx[b], my = p.mry[b], mz = p.mrz[b];
        const double mn = mx * nx + my * ny + mz * nz;
        const double kr = 2.25 * sn * p.rolling[b] * p.rolling[b] * r_eff * r_eff;
        mx -= mn * nx, my -= mn * ny, mz -= mn * nz;
        mx -= kr * dt * wrx, my -= kr * dt * wry, mz -= kr * dt * wrz;
        const double m2 = mx * mx + my * my + mz * mz;
        const bool at_limit = m2 > m_max * m_max;
        const double cap = at_limit ? m_max / std::sqrt(m2) : 1.0;
        mx *= cap, my *= cap, mz *= cap;
        p.mrx[b] = mx, p.mry[b] = my, p.mrz[b] = mz;
        const bool damped = !at_limit & (p.rolling_damping[b] > 0.0);
        const double damp = damped ? p.rolling_damping[b] * 2.0 * std::sqrt(i_eff * kr) : 0.0;
        tx = mx - damp * wrx, ty = my - damp * wry, tz = mz - damp * wrz;
      }
    }
    p.tx[b] = tx, p.ty[b] = ty, p.tz[b] = tz;
  }
}

}  // namespace demvof::dem
