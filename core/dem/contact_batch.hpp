#pragma once
// Sphere-sphere contacts in batches: the force loop collects up to kSize touching pairs
// (their separation, slots, list entry and pair of types); the kernel transposes both
// spheres' motion records into the batch, reads the springs and the pair constants by
// index, and evaluates Hertz-Mindlin for all in one vectorised loop (the square roots
// and divisions of one contact no longer wait for each other); the force loop scatters
// the forces and writes the springs back. The model is
// the one of hertz_mindlin() (hertz_mindlin.hpp, docs/theory.md "DEM contact model"),
// written without branches; tests/test_dem_contact.cpp holds the two together.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "dem/hertz_mindlin.hpp"

namespace demvof::dem {

/// Of a sphere, what the contact kernel reads besides v and w: one record of
/// motion::kStride values (a cache line) per slot, written by the first half kick: the
/// dashpots' prediction of the change of v and w to the step's end (half a step of the
/// last accelerations, theory D-6a), mass and moment of inertia. The kernel loads four
/// spheres' records (and their v and w) as vectors and transposes them into the batch
/// (transpose_motion) instead of gathering 14 values a sphere one by one.
namespace motion {
constexpr std::size_t kStride = 8;  ///< values a record: dv_end, dw_end, mass, inertia
constexpr std::size_t kRecordDvEnd = 0, kRecordDwEnd = 3, kRecordMass = 6, kRecordInertia = 7;
// in the batch (PairBatch::motion_i, motion_j): v, w, then the record
constexpr std::size_t kV = 0, kW = 3, kRecord = 6;
constexpr std::size_t kDvEnd = kRecord + kRecordDvEnd, kDwEnd = kRecord + kRecordDwEnd;
constexpr std::size_t kMass = kRecord + kRecordMass, kInertia = kRecord + kRecordInertia;
constexpr std::size_t kValues = kRecord + kStride;
}  // namespace motion

/// Where the batch kernel reads the spheres and reads and writes the contacts' springs.
struct SphereState {
  const double* v = nullptr;        ///< per slot: 3 values (the particle arrays)
  const double* w = nullptr;
  const double* motion = nullptr;   ///< per slot: motion::kStride values (layout above)
  const double* history = nullptr;  ///< per list entry: tangential spring, rolling spring (EPSD)
  std::size_t history_stride = 0;   ///< values per entry (3, or 6 with EPSD)
  const PairConstants* constants = nullptr;  ///< per pair of types
};

struct PairBatch {
  static constexpr int kSize = 32;
  static constexpr int kLanes = 8;  ///< the kernel evaluates whole multiples of this (padded)
  static_assert(kSize % kLanes == 0);
  int count = 0;
  // inputs, written by the force loop (i: the list row's sphere; j: its partner)
  alignas(64) double rx[kSize], ry[kSize], rz[kSize];  ///< x_i - x_j (nearest image)
  alignas(64) double ri[kSize], rj[kSize];             ///< radii
  alignas(64) std::size_t slot_i[kSize], slot_j[kSize];
  alignas(64) std::size_t entry[kSize];  ///< the contact's neighbour-list entry (its springs)
  alignas(64) std::size_t pair[kSize];   ///< index of the pair's constants
  // the spheres' motion records, transposed: value c of lane b's i and j
  alignas(64) double motion_i[motion::kValues][kSize], motion_j[motion::kValues][kSize];
  // outputs: the springs (written back by the caller: a store through each contact's
  // index would be a scatter, which keeps GCC from vectorising the loop), the force on
  // i (j takes its negative) and the torques on i and on j
  alignas(64) double hx[kSize], hy[kSize], hz[kSize], mrx[kSize], mry[kSize], mrz[kSize];
  alignas(64) double fx[kSize], fy[kSize], fz[kSize];
  alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
};

/// Lanes b .. b+3 of the spheres `slot` into out[c][b .. b+3] (c: motion::kV ...): per
/// sphere, v and w (3 values each) and the record (2 x 4) loaded as vectors of 4, and a
/// 4 x 4 transpose per four values, in GCC's generic vectors (AVX registers where there
/// are, pairs of SSE2 registers otherwise).
[[gnu::always_inline]] inline void transpose_motion(const SphereState& s, const std::size_t* slot, int b,
                                                    double (*out)[PairBatch::kSize]) {
  typedef double v4d __attribute__((vector_size(32)));
  typedef long long v4i __attribute__((vector_size(32)));
  // four rows (one a sphere) to columns; the first `columns` of them stored from row q
  const auto transpose = [&](const v4d (&r)[4], std::size_t q, int columns) __attribute__((always_inline)) {
    constexpr v4i kEven = {0, 4, 2, 6}, kOdd = {1, 5, 3, 7}, kLow = {0, 1, 4, 5}, kHigh = {2, 3, 6, 7};
    const v4d ab_even = __builtin_shuffle(r[0], r[1], kEven), ab_odd = __builtin_shuffle(r[0], r[1], kOdd);
    const v4d cd_even = __builtin_shuffle(r[2], r[3], kEven), cd_odd = __builtin_shuffle(r[2], r[3], kOdd);
    const v4d col[4] = {__builtin_shuffle(ab_even, cd_even, kLow), __builtin_shuffle(ab_odd, cd_odd, kLow),
                        __builtin_shuffle(ab_even, cd_even, kHigh), __builtin_shuffle(ab_odd, cd_odd, kHigh)};
    for (int k = 0; k < columns; ++k) std::memcpy(&out[q + static_cast<std::size_t>(k)][b], &col[k], sizeof(v4d));
  };
  typedef double v2d __attribute__((vector_size(16)));
  v4d rv[4], rw[4], r0[4], r1[4];
  for (int l = 0; l < 4; ++l) {
    const std::size_t i = slot[b + l];
    // v and w, three values each: a pair and the third (a copy of 3 values went through
    // the stack, and the vector's load then waited for the copy's stores)
    v2d vxy, wxy;
    std::memcpy(&vxy, s.v + 3 * i, sizeof vxy), std::memcpy(&wxy, s.w + 3 * i, sizeof wxy);
    const v2d vz = {s.v[3 * i + 2], 0.0}, wz = {s.w[3 * i + 2], 0.0};
    rv[l] = __builtin_shufflevector(vxy, vz, 0, 1, 2, 3), rw[l] = __builtin_shufflevector(wxy, wz, 0, 1, 2, 3);
    std::memcpy(&r0[l], s.motion + motion::kStride * i, sizeof(v4d));
    std::memcpy(&r1[l], s.motion + motion::kStride * i + 4, sizeof(v4d));
  }
  transpose(rv, motion::kV, 3);
  transpose(rw, motion::kW, 3);
  transpose(r0, motion::kRecord, 4);
  transpose(r1, motion::kRecord + 4, 4);
}

/// Evaluate every contact of the batch (overlap > 0 for each: the caller filtered them);
/// returns the largest overlap over the smaller diameter of the pair (0 for none).
/// The lanes from count to the next multiple of kLanes are overwritten (padding).
/// OneType: all pairs have the constants s.constants[0], held in registers rather than
/// gathered contact by contact.
template <RollingModel Model, bool OneType>
[[gnu::always_inline]] inline double hertz_mindlin_batch(PairBatch& p, const SphereState& s, double dt, double inv_dt) {
  if (p.count == 0) return 0.0;
  // The lanes up to the next multiple of 8 (the widest vector, AVX-512) get copies of the
  // first contact, so that the loop runs in the vector registers to its end instead of a
  // scalar remainder of up to 7 contacts (a quarter of the kernel's samples in a bed,
  // though padded lanes cost about as much: the same speed). Their outputs are not read.
  const int count = (p.count + PairBatch::kLanes - 1) / PairBatch::kLanes * PairBatch::kLanes;
  for (int b = p.count; b < count; ++b) {
    p.rx[b] = p.rx[0], p.ry[b] = p.ry[0], p.rz[b] = p.rz[0], p.ri[b] = p.ri[0], p.rj[b] = p.rj[0];
    p.slot_i[b] = p.slot_i[0], p.slot_j[b] = p.slot_j[0], p.entry[b] = p.entry[0], p.pair[b] = p.pair[0];
  }
  static_assert(PairBatch::kLanes % 4 == 0 && motion::kStride == 8);
  for (int b = 0; b < count; b += 4) {
    transpose_motion(s, p.slot_i, b, p.motion_i);
    transpose_motion(s, p.slot_j, b, p.motion_j);
  }
  const std::size_t hs = s.history_stride;
  const PairConstants first = s.constants[0];
  double overlap_ratio = 0.0;
#pragma omp simd reduction(max : overlap_ratio)
  for (int b = 0; b < count; ++b) {
    const PairConstants& c = OneType ? first : s.constants[p.pair[b]];
    // the springs indexed from the array itself (through a pointer to the entry, GCC
    // does not take its second and third value for gathers and leaves the loop scalar)
    const std::size_t e = hs * p.entry[b];
    constexpr bool kRolling = Model != RollingModel::none;
    // Square roots and divisions take the divider, several times the cost of a multiply
    // and not pipelined: the divisions of one stage share one reciprocal of their
    // product (stage A: the distance, the effective radius, mass and inertia, the
    // spring's rotation, the overlap ratio; stage B: the friction cap, the spring's hold
    // and the rolling cap), 8 divider operations a contact instead of 14 (measured the
    // same speed: the divider is not what bounds this loop).
    const double d2 = p.rx[b] * p.rx[b] + p.ry[b] * p.ry[b] + p.rz[b] * p.rz[b];
    const double d = std::sqrt(d2);
    const double ri = p.ri[b], rj = p.rj[b];
    const double overlap = ri + rj - d;
    using namespace motion;
    const double mi = p.motion_i[kMass][b], mj = p.motion_j[kMass][b];
    const double ii = kRolling ? p.motion_i[kInertia][b] : 1.0;
    const double ij = kRolling ? p.motion_j[kInertia][b] : 1.0;
    const double sr = ri + rj, sm = mi + mj, si = kRolling ? ii + ij : 1.0;
    // tangential spring, to be turned into the current tangent plane with its length
    // kept: |h - (h.n) n|^2 d^2 = |h|^2 d^2 - (h.r)^2, known before n is
    double hx = s.history[e], hy = s.history[e + 1], hz = s.history[e + 2];
    const double hr = hx * p.rx[b] + hy * p.ry[b] + hz * p.rz[b];
    const double len2 = hx * hx + hy * hy + hz * hz;
    const double proj2_d2 = len2 * d2 - hr * hr;
    // a spring shorter than 1e-80 m is not turned (the product below must not underflow)
    const bool turn = (hr != 0.0) & (proj2_d2 > 1e-160 * d2);
    const double pd = turn ? proj2_d2 : 1.0;
    // one reciprocal of the product of d, R_i + R_j, m_i + m_j, I_i + I_j, the spring's
    // projection and the smaller diameter: each by the product of the others
    const double dm = 2.0 * std::min(ri, rj);
    const double up_r = d * sr, up_m = up_r * sm, up_i = up_m * si, up_p = up_i * pd;  // products from the left
    const double dn_p = pd * dm, dn_i = si * dn_p, dn_m = sm * dn_i, dn_r = sr * dn_m;  // from the right
    const double inv_a = 1.0 / (up_p * dm);
    const double inv_d = inv_a * dn_r;
    const double r_eff = ri * rj * (d * dn_m) * inv_a, m_eff = mi * mj * (up_r * dn_i) * inv_a;
    const double i_eff = ii * ij * (up_m * dn_p) * inv_a;
    const double keep = turn ? std::sqrt(len2 * d2 * (up_i * dm) * inv_a) : 1.0;
    overlap_ratio = std::max(overlap_ratio, overlap * up_p * inv_a);
    const double nx = p.rx[b] * inv_d, ny = p.ry[b] * inv_d, nz = p.rz[b] * inv_d;
    const auto& ai = p.motion_i;  // [value][lane]
    const auto& aj = p.motion_j;
    const double wix = ai[kW][b], wiy = ai[kW + 1][b], wiz = ai[kW + 2][b];
    const double wjx = aj[kW][b], wjy = aj[kW + 1][b], wjz = aj[kW + 2][b];
    const double eix = wix + ai[kDwEnd][b], eiy = wiy + ai[kDwEnd + 1][b], eiz = wiz + ai[kDwEnd + 2][b];
    const double ejx = wjx + aj[kDwEnd][b], ejy = wjy + aj[kDwEnd + 1][b], ejz = wjz + aj[kDwEnd + 2][b];
    const double dvx = ai[kV][b] - aj[kV][b], dvy = ai[kV + 1][b] - aj[kV + 1][b], dvz = ai[kV + 2][b] - aj[kV + 2][b];
    const double dex = dvx + ai[kDvEnd][b] - aj[kDvEnd][b], dey = dvy + ai[kDvEnd + 1][b] - aj[kDvEnd + 1][b];
    const double dez = dvz + ai[kDvEnd + 2][b] - aj[kDvEnd + 2][b];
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

    // tangential spring: in the tangent plane, its length kept, plus this step's slip
    const double hn = hr * inv_d;
    hx -= hn * nx, hy -= hn * ny, hz -= hn * nz;
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    const double etx = ex - vn_end * nx, ety = ey - vn_end * ny, etz = ez - vn_end * nz;
    hx = hx * keep + vtx * dt, hy = hy * keep + vty * dt, hz = hz * keep + vtz * dt;
    const double st = 8.0 * c.g_eff * sqrt_rd;
    const double ct = c.tangential_dashpot_ratio * cn;
    double ftx = -st * hx - ct * etx, fty = -st * hy - ct * ety, ftz = -st * hz - ct * etz;
    const double ft_max = c.friction * fn;
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const bool slide = ft2 > ft_max * ft_max;

    // rolling: the relative rotation in the tangent plane and the torque's limit
    const double wx = wix - wjx, wy = wiy - wjy, wz = wiz - wjz;
    const double wn = wx * nx + wy * ny + wz * nz;
    const double wrx = wx - wn * nx, wry = wy - wn * ny, wrz = wz - wn * nz;
    const double m_max = c.rolling * r_eff * fn_el;
    // EPSD: the spring on the relative rotation, before its cap
    double mx = 0.0, my = 0.0, mz = 0.0, kr = 0.0;
    if constexpr (Model == RollingModel::epsd) {
      mx = s.history[e + 3], my = s.history[e + 4], mz = s.history[e + 5];
      const double mn = mx * nx + my * ny + mz * nz;
      kr = 2.25 * sn * c.rolling * c.rolling * r_eff * r_eff;
      mx -= mn * nx, my -= mn * ny, mz -= mn * nz;
      mx -= kr * dt * wrx, my -= kr * dt * wry, mz -= kr * dt * wrz;
    }
    // stage B: |F_t| (sliding), S_t (the held spring), |w_r| (CDT) or |M_r| (EPSD)
    const double roll2 = Model == RollingModel::cdt ? wrx * wrx + wry * wry + wrz * wrz : mx * mx + my * my + mz * mz;
    const double ft_abs = slide ? std::sqrt(ft2) : 1.0;
    const double st_g = st > 0.0 ? st : 1.0;
    const double roll_abs = kRolling && roll2 > 0.0 ? std::sqrt(roll2) : 1.0;
    const double inv_b = 1.0 / (ft_abs * st_g * roll_abs);
    const double scale = slide ? ft_max * (st_g * roll_abs) * inv_b : 1.0;
    ftx *= scale, fty *= scale, ftz *= scale;
    // sliding: the spring holds what friction allows
    const bool hold = slide & (st > 0.0);
    const double inv_st = (ft_abs * roll_abs) * inv_b;
    p.hx[b] = hold ? -(ftx + ct * etx) * inv_st : hx;
    p.hy[b] = hold ? -(fty + ct * ety) * inv_st : hy;
    p.hz[b] = hold ? -(ftz + ct * etz) * inv_st : hz;
    p.fx[b] = fn * nx + ftx, p.fy[b] = fn * ny + fty, p.fz[b] = fn * nz + ftz;
    // n x F_t: i takes -R_i of it, j -R_j (theory 5.3)
    const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;

    // rolling resistance about axes in the tangent plane
    double tx = 0.0, ty = 0.0, tz = 0.0;
    if constexpr (Model == RollingModel::cdt) {
      // constant magnitude, opposing rolling; never more than stops it in one step
      const double stop = i_eff * inv_dt;
      const double k = stop * stop * roll2 <= m_max * m_max ? stop : m_max * (ft_abs * st_g) * inv_b;
      tx = -k * wrx, ty = -k * wry, tz = -k * wrz;
    } else if constexpr (Model == RollingModel::epsd) {
      // capped at the limit, optional dashpot below it
      const bool at_limit = roll2 > m_max * m_max;
      const double cap = at_limit ? m_max * (ft_abs * st_g) * inv_b : 1.0;
      mx *= cap, my *= cap, mz *= cap;
      p.mrx[b] = mx, p.mry[b] = my, p.mrz[b] = mz;
      const bool damped = !at_limit & (c.rolling_damping > 0.0);
      const double damp = damped ? c.rolling_damping * 2.0 * std::sqrt(i_eff * kr) : 0.0;
      tx = mx - damp * wrx, ty = my - damp * wry, tz = mz - damp * wrz;
    }
    p.tix[b] = tx - ri * cx, p.tiy[b] = ty - ri * cy, p.tiz[b] = tz - ri * cz;
    p.tjx[b] = -(rj * cx + tx), p.tjy[b] = -(rj * cy + ty), p.tjz[b] = -(rj * cz + tz);
  }
  return overlap_ratio;
}

}  // namespace demvof::dem
