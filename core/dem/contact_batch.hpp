#pragma once
// Sphere-sphere contacts in batches: the force loop collects up to kSize touching pairs
// (their separation, slots, list entry and pair of types), one loop over them reads the
// spheres' motion, the springs and the pair constants by index and evaluates
// Hertz-Mindlin for all (vectorised: the indexed reads are gathered into the vector
// registers, and the square roots and divisions of one contact no longer wait for each
// other), and the force loop scatters the forces and writes the springs back. The model is
// the one of hertz_mindlin() (hertz_mindlin.hpp, docs/theory.md "DEM contact model"),
// written without branches; tests/test_dem_contact.cpp holds the two together.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "dem/hertz_mindlin.hpp"

namespace demvof::dem {

/// Where the batch kernel reads the spheres (the engine's arrays, 3 values a sphere for
/// the vectors) and reads and writes the contacts' springs.
struct SphereState {
  const double* v = nullptr;
  const double* w = nullptr;
  const double* dv_end = nullptr;  ///< v at the step's end minus v (D-6a)
  const double* dw_end = nullptr;
  const double* mass = nullptr;
  const double* inertia = nullptr;
  const double* history = nullptr;  ///< per list entry: tangential spring, rolling spring (EPSD)
  std::size_t history_stride = 0;   ///< values per entry (3, or 6 with EPSD)
  const PairConstants* constants = nullptr;  ///< per pair of types
};

struct PairBatch {
  static constexpr int kSize = 32;
  int count = 0;
  // inputs, written by the force loop (i: the list row's sphere; j: its partner)
  alignas(64) double rx[kSize], ry[kSize], rz[kSize];  ///< x_i - x_j (nearest image)
  alignas(64) double ri[kSize], rj[kSize];             ///< radii
  alignas(64) std::size_t slot_i[kSize], slot_j[kSize];
  alignas(64) std::size_t entry[kSize];  ///< the contact's neighbour-list entry (its springs)
  alignas(64) std::size_t pair[kSize];   ///< index of the pair's constants
  // outputs: the springs (written back by the caller: a store through each contact's
  // index would be a scatter, which keeps GCC from vectorising the loop), force on i,
  // n x F_t, rolling torque on i, overlap
  alignas(64) double hx[kSize], hy[kSize], hz[kSize], mrx[kSize], mry[kSize], mrz[kSize];
  alignas(64) double fx[kSize], fy[kSize], fz[kSize], cx[kSize], cy[kSize], cz[kSize];
  alignas(64) double tx[kSize], ty[kSize], tz[kSize], overlap[kSize];
};

/// Evaluate every contact of the batch (overlap > 0 for each: the caller filtered them).
/// OneType: all pairs have the constants s.constants[0], held in registers rather than
/// gathered contact by contact.
template <RollingModel Model, bool OneType>
[[gnu::always_inline]] inline void hertz_mindlin_batch(PairBatch& p, const SphereState& s, double dt, double inv_dt) {
  const int count = p.count;
  const std::size_t hs = s.history_stride;
  const PairConstants first = s.constants[0];
#pragma omp simd
  for (int b = 0; b < count; ++b) {
    const std::size_t i = 3 * p.slot_i[b], j = 3 * p.slot_j[b];
    const PairConstants& c = OneType ? first : s.constants[p.pair[b]];
    // the springs indexed from the array itself (through a pointer to the entry, GCC
    // does not take its second and third value for gathers and leaves the loop scalar)
    const std::size_t e = hs * p.entry[b];
    const double d2 = p.rx[b] * p.rx[b] + p.ry[b] * p.ry[b] + p.rz[b] * p.rz[b];
    const double d = std::sqrt(d2), inv_d = 1.0 / d;
    const double nx = p.rx[b] * inv_d, ny = p.ry[b] * inv_d, nz = p.rz[b] * inv_d;
    const double ri = p.ri[b], rj = p.rj[b];
    const double overlap = ri + rj - d;
    const double mi = s.mass[p.slot_i[b]], mj = s.mass[p.slot_j[b]];
    const double ii = s.inertia[p.slot_i[b]], ij = s.inertia[p.slot_j[b]];
    const double r_eff = ri * rj / (ri + rj), m_eff = mi * mj / (mi + mj);
    const double i_eff = ii * ij / (ii + ij);
    const double wix = s.w[i], wiy = s.w[i + 1], wiz = s.w[i + 2];
    const double wjx = s.w[j], wjy = s.w[j + 1], wjz = s.w[j + 2];
    const double eix = wix + s.dw_end[i], eiy = wiy + s.dw_end[i + 1], eiz = wiz + s.dw_end[i + 2];
    const double ejx = wjx + s.dw_end[j], ejy = wjy + s.dw_end[j + 1], ejz = wjz + s.dw_end[j + 2];
    const double dvx = s.v[i] - s.v[j], dvy = s.v[i + 1] - s.v[j + 1], dvz = s.v[i + 2] - s.v[j + 2];
    const double dex = dvx + s.dv_end[i] - s.dv_end[j], dey = dvy + s.dv_end[i + 1] - s.dv_end[j + 1];
    const double dez = dvz + s.dv_end[i + 2] - s.dv_end[j + 2];
    // contact-point velocity of i relative to j: dv + w_i x (-R_i n) - w_j x (R_j n)
    const double vx = dvx - ri * (wiy * nz - wiz * ny) - rj * (wjy * nz - wjz * ny);
    const double vy = dvy - ri * (wiz * nx - wix * nz) - rj * (wjz * nx - wjx * nz);
    const double vz = dvz - ri * (wix * ny - wiy * nx) - rj * (wjx * ny - wjy * nx);
    const double ex = dex - ri * (eiy * nz - eiz * ny) - rj * (ejy * nz - ejz * ny);
    const double ey = dey - ri * (eiz * nx - eix * nz) - rj * (ejz * nx - ejx * nz);
    const double ez = dez - ri * (eix * ny - eiy * nx) - rj * (ejx * ny - ejy * nx);

    // normal: Hertz spring and the restitution's dashpot, no tension
    const double sqrt_rd = std::sqrt(r_eff * overlap);
    const double fn_el = 4.0 / 3.0 * c.e_eff * sqrt_rd * overlap;
    const double sn = 2.0 * c.e_eff * sqrt_rd;
    const double vn = vx * nx + vy * ny + vz * nz, vn_end = ex * nx + ey * ny + ez * nz;
    const double cn = c.gamma * std::sqrt(sn * m_eff);
    const double fn = std::max(0.0, fn_el - cn * vn_end);

    // tangential spring: into the current tangent plane, its length kept
    double hx = s.history[e], hy = s.history[e + 1], hz = s.history[e + 2];
    const double hn = hx * nx + hy * ny + hz * nz;
    const double len2 = hx * hx + hy * hy + hz * hz;
    hx -= hn * nx, hy -= hn * ny, hz -= hn * nz;
    const double proj2 = hx * hx + hy * hy + hz * hz;
    const double keep = ((hn != 0.0) & (proj2 > 0.0)) ? std::sqrt(len2 / proj2) : 1.0;
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    const double etx = ex - vn_end * nx, ety = ey - vn_end * ny, etz = ez - vn_end * nz;
    hx = hx * keep + vtx * dt, hy = hy * keep + vty * dt, hz = hz * keep + vtz * dt;
    const double st = 8.0 * c.g_eff * sqrt_rd;
    const double ct = c.tangential_dashpot_ratio * cn;
    double ftx = -st * hx - ct * etx, fty = -st * hy - ct * ety, ftz = -st * hz - ct * etz;
    const double ft_max = c.friction * fn;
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
      const double wx = wix - wjx, wy = wiy - wjy, wz = wiz - wjz;
      const double wn = wx * nx + wy * ny + wz * nz;
      const double wrx = wx - wn * nx, wry = wy - wn * ny, wrz = wz - wn * nz;
      const double m_max = c.rolling * r_eff * fn_el;
      if constexpr (Model == RollingModel::cdt) {
        // constant magnitude, opposing rolling; never more than stops it in one step
        const double w2 = wrx * wrx + wry * wry + wrz * wrz;
        const double stop = i_eff * inv_dt;
        const double k = stop * stop * w2 <= m_max * m_max ? stop : m_max / std::sqrt(w2);
        tx = -k * wrx, ty = -k * wry, tz = -k * wrz;
      } else {
        // EPSD: spring on the relative rotation, capped at the limit, optional dashpot
        double mx = s.history[e + 3], my = s.history[e + 4], mz = s.history[e + 5];
        const double mn = mx * nx + my * ny + mz * nz;
        const double kr = 2.25 * sn * c.rolling * c.rolling * r_eff * r_eff;
        mx -= mn * nx, my -= mn * ny, mz -= mn * nz;
        mx -= kr * dt * wrx, my -= kr * dt * wry, mz -= kr * dt * wrz;
        const double m2 = mx * mx + my * my + mz * mz;
        const bool at_limit = m2 > m_max * m_max;
        const double cap = at_limit ? m_max / std::sqrt(m2) : 1.0;
        mx *= cap, my *= cap, mz *= cap;
        p.mrx[b] = mx, p.mry[b] = my, p.mrz[b] = mz;
        const bool damped = !at_limit & (c.rolling_damping > 0.0);
        const double damp = damped ? c.rolling_damping * 2.0 * std::sqrt(i_eff * kr) : 0.0;
        tx = mx - damp * wrx, ty = my - damp * wry, tz = mz - damp * wrz;
      }
    }
    p.tx[b] = tx, p.ty[b] = ty, p.tz[b] = tz;
  }
}

}  // namespace demvof::dem
