#pragma once
// Sphere-sphere contacts in batches: the force loop collects up to kSize touching pairs
// (their separation, slots, list entry and pair of types); the kernel transposes both
// spheres' motion records into the batch, reads the springs and the pair constants by
// index, and evaluates Hertz-Mindlin for all in one vectorised loop (the square roots
// and divisions of one contact no longer wait for each other); the force loop scatters
// the forces and writes the springs back. The model is
// the one of hertz_mindlin() (hertz_mindlin.hpp, docs/theory.md "DEM contact model"),
// written without branches; tests/test_dem_contact.cpp holds the two together. The same
// lane code runs in AVX-512 vectors of eight in contact_kernel_avx512.cpp, which loads
// each sphere's values as rows and transposes them in registers (transpose8).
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
  const PairConstants* constants = nullptr;  ///< per pair of types
  /// Non-zero where every sphere's mass and inertia are those add() gives its radius,
  /// m = ((c R) R) R and I = ((0.4 m) R) R with this c = rho 4/3 pi (Engine::rebuild): the
  /// AVX-512 kernel then computes them from the batch's radii, the same bits, instead of
  /// gathering them.
  double mass_per_cubed_radius = 0.0;
  /// Non-zero where moreover every sphere has this one radius (a monodisperse bed): the
  /// AVX-512 kernel then takes R* = R/2, m* = m/2 and I* = I/2 as they are, not from the
  /// product of the two spheres' over their sum, nor the partner's mass and inertia.
  double uniform_radius = 0.0;
};

struct PairBatch {
  static constexpr int kSize = 32;  ///< the kernel evaluates at most this many contacts
  static constexpr int kLanes = 8;  ///< the kernel evaluates whole multiples of this (padded)
  static_assert(kSize % kLanes == 0);
  /// The inputs hold up to two batches: the force loop adds a whole row's piece (the
  /// near lists' walk eight pairs) and then evaluates the first kSize contacts, and
  /// carry_over moves the rest to the front. A batch cut at the last row that fitted
  /// left room for up to a row's pairs (3.4 on average in a settled bed), evaluated as
  /// padding.
  static constexpr int kCapacity = 2 * kSize;
  int count = 0;
  /// Written by the kernel: the largest |F|^2 of the contacts it evaluated (the bound on
  /// the spheres' accelerations that lets Engine::run fuse two half kicks)
  double force2_max = 0.0;
  // inputs, written by the force loop (i: the list row's sphere; j: its partner)
  alignas(64) double rx[kCapacity], ry[kCapacity], rz[kCapacity];  ///< x_i - x_j (nearest image)
  alignas(64) double ri[kCapacity], rj[kCapacity];                 ///< radii
  alignas(64) std::size_t slot_i[kCapacity], slot_j[kCapacity];
  alignas(64) std::size_t entry[kCapacity];  ///< where its springs are: its near-list place, or its list entry
  alignas(64) std::size_t pair[kCapacity];   ///< index of the pair's constants
  // the spheres' motion records, transposed: value c of lane b's i and j (LaneMath only)
  alignas(64) double motion_i[motion::kValues][kSize], motion_j[motion::kValues][kSize];
  // the springs: copied in by the force loop (hx .. hz, and mrx .. mrz with EPSD) and
  // overwritten with their new values (written back by the force loop: a store through
  // each contact's index would be a scatter, which keeps GCC from vectorising the loop,
  // and the loads through it were gathers, emulated one value at a time)
  alignas(64) double hx[kCapacity], hy[kCapacity], hz[kCapacity], mrx[kCapacity], mry[kCapacity], mrz[kCapacity];
  // outputs: the force on i (j takes its negative) and the torques on i and on j
  alignas(64) double fx[kSize], fy[kSize], fz[kSize];
  alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];

  /// Lane q's inputs: the pair (i, j) with separation r and radii ri, rj, its springs h
  /// at `entry` (with EPSD the rolling spring too) and its pair of types. The force loop
  /// writes every pair it tests at the next lane, which only a touching one keeps.
  void put(int q, const double* r, double r_i, double r_j, std::size_t i, std::size_t j, std::size_t at, const double* h,
           bool epsd, std::size_t pair_of_types) {
    rx[q] = r[0], ry[q] = r[1], rz[q] = r[2], ri[q] = r_i, rj[q] = r_j;
    slot_i[q] = i, slot_j[q] = j, entry[q] = at;
    hx[q] = h[0], hy[q] = h[1], hz[q] = h[2];
    if (epsd) mrx[q] = h[3], mry[q] = h[4], mrz[q] = h[5];
    pair[q] = pair_of_types;
  }

  /// The inputs of the contacts `done` .. total - 1 to the front, once the first `done`
  /// have been evaluated and scattered: they stay in order, and count becomes their number.
  void carry_over(int done, int total) {
    // Up to 8 left (the near lists' walk adds 8 pairs at a time): 8 lanes copied whole, in
    // vectors (the lanes past `total` are within the inputs and not read). A loop of
    // varying length became a memmove call per array, 3 % of the bed's time.
    const auto move = [this, done](int lanes) __attribute__((always_inline)) {
      for (int b = 0; b < lanes; ++b) {
        const int a = done + b;
        rx[b] = rx[a], ry[b] = ry[a], rz[b] = rz[a], ri[b] = ri[a], rj[b] = rj[a];
        slot_i[b] = slot_i[a], slot_j[b] = slot_j[a], entry[b] = entry[a], pair[b] = pair[a];
        hx[b] = hx[a], hy[b] = hy[a], hz[b] = hz[a], mrx[b] = mrx[a], mry[b] = mry[a], mrz[b] = mrz[a];
      }
    };
    static_assert(kCapacity >= kSize + kLanes);
    if (total - done <= kLanes && done + kLanes <= kCapacity)
      move(kLanes);
    else
      move(total - done);
    count = total - done;
  }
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

/// The arithmetic the contact law and the pairs' kernel are written in: here one lane (a
/// double) of a loop the compiler vectorises; contact_kernel_avx512.cpp has eight lanes
/// of an AVX-512 vector, with the square roots and reciprocals from the processor's
/// estimates refined by Newton's method instead of the divider.
struct LaneMath {
  using V = double;
  using M = bool;
  static constexpr int kLanes = 1;
  static V splat(double x) { return x; }
  static V load(const double* a) { return *a; }
  static void store(double* a, V v) { *a = v; }
  static V sqrt(V x) { return std::sqrt(x); }
  static V recip(V x) { return 1.0 / x; }
  static V max(V a, V b) { return std::max(a, b); }
  static V min(V a, V b) { return std::min(a, b); }
  static V select(M m, V a, V b) { return m ? a : b; }
  static M both(M a, M b) { return a & b; }
};

/// One contact's geometry and relative motion, as the contact law takes them: a lane of
/// a batch (sphere-sphere or sphere-wall), the same quantities as ContactGeometry's.
template <class V>
struct LawInputOf {
  V nx, ny, nz;                 ///< unit normal, from the partner to i
  V overlap, r_eff, m_eff, i_eff;
  V vx, vy, vz;                 ///< i's contact point relative to the partner's (half step)
  V ex, ey, ez;                 ///< the same at the step's end, predicted (theory D-6a)
  V wx, wy, wz;                 ///< i's angular velocity relative to the partner's
  V hx, hy, hz;                 ///< the tangential spring as stored
  V hn, keep;                   ///< its normal part, and the factor that keeps its length once turned
  V mx, my, mz;                 ///< the rolling spring as stored (EPSD)
};
using LawInput = LawInputOf<double>;
/// The force on i, the springs, n x F_t (i takes -R_i of it, a sphere partner -R_j) and
/// the rolling torque on i (a sphere partner takes its negative).
template <class V>
struct LawResultOf {
  V fx, fy, fz, hx, hy, hz, mrx, mry, mrz, cx, cy, cz, tx, ty, tz;
};
using LawResult = LawResultOf<double>;

/// The contact law of hertz_mindlin(), without branches, for one lane of a vectorised
/// loop (inlined there), or a vector of lanes: from the normal force on. Stage B's
/// divisions share one reciprocal (the friction cap, the spring's hold and the rolling cap).
template <RollingModel Model, class Math = LaneMath>
[[gnu::always_inline]] inline LawResultOf<typename Math::V> contact_law(const PairConstants& c, const LawInputOf<typename Math::V>& in,
                                                                        double dt, double inv_dt) {
  using V = typename Math::V;
  using M = typename Math::M;
  constexpr bool kRolling = Model != RollingModel::none;
  const V zero = Math::splat(0.0), one = Math::splat(1.0);
  const V nx = in.nx, ny = in.ny, nz = in.nz, overlap = in.overlap;
  const V r_eff = in.r_eff, m_eff = in.m_eff, i_eff = in.i_eff;
  const V vx = in.vx, vy = in.vy, vz = in.vz, ex = in.ex, ey = in.ey, ez = in.ez;
  const V wx = in.wx, wy = in.wy, wz = in.wz, hn = in.hn, keep = in.keep;
  V hx = in.hx, hy = in.hy, hz = in.hz, mx = in.mx, my = in.my, mz = in.mz;
  LawResultOf<V> out{};
  // normal: Hertz spring and the restitution's dashpot, no tension
  const V sqrt_rd = Math::sqrt(r_eff * overlap);
  const V fn_el = 4.0 / 3.0 * c.e_eff * sqrt_rd * overlap;
  const V sn = 2.0 * c.e_eff * sqrt_rd;
  const V vn = vx * nx + vy * ny + vz * nz, vn_end = ex * nx + ey * ny + ez * nz;
  const V cn = c.gamma * Math::sqrt(sn * m_eff);
  const V fn = Math::max(zero, fn_el - cn * vn_end);

  // tangential spring: in the tangent plane, its length kept, plus this step's slip
  hx -= hn * nx, hy -= hn * ny, hz -= hn * nz;
  const V vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
  const V etx = ex - vn_end * nx, ety = ey - vn_end * ny, etz = ez - vn_end * nz;
  hx = hx * keep + vtx * dt, hy = hy * keep + vty * dt, hz = hz * keep + vtz * dt;
  const V st = 8.0 * c.g_eff * sqrt_rd;
  const V ct = c.tangential_dashpot_ratio * cn;
  V ftx = -st * hx - ct * etx, fty = -st * hy - ct * ety, ftz = -st * hz - ct * etz;
  const V ft_max = c.friction * fn;
  const V ft2 = ftx * ftx + fty * fty + ftz * ftz;
  const M slide = ft2 > ft_max * ft_max;

  // rolling: the relative rotation in the tangent plane and the torque's limit
  const V wn = wx * nx + wy * ny + wz * nz;
  const V wrx = wx - wn * nx, wry = wy - wn * ny, wrz = wz - wn * nz;
  const V m_max = c.rolling * r_eff * fn_el;
  // EPSD: the spring on the relative rotation, before its cap
  V kr = zero;
  if constexpr (Model == RollingModel::epsd) {
    const V mn = mx * nx + my * ny + mz * nz;
    kr = 2.25 * sn * c.rolling * c.rolling * r_eff * r_eff;
    mx -= mn * nx, my -= mn * ny, mz -= mn * nz;
    mx -= kr * dt * wrx, my -= kr * dt * wry, mz -= kr * dt * wrz;
  }
  // stage B: |F_t| (sliding), S_t (the held spring), |w_r| (CDT) or |M_r| (EPSD)
  const V roll2 = Model == RollingModel::cdt ? wrx * wrx + wry * wry + wrz * wrz : mx * mx + my * my + mz * mz;
  const V ft_abs = Math::select(slide, Math::sqrt(ft2), one);
  const V st_g = Math::select(st > 0.0, st, one);
  const V roll_abs = kRolling ? Math::select(roll2 > 0.0, Math::sqrt(roll2), one) : one;
  const V inv_b = Math::recip(ft_abs * st_g * roll_abs);
  const V scale = Math::select(slide, ft_max * (st_g * roll_abs) * inv_b, one);
  ftx *= scale, fty *= scale, ftz *= scale;
  // sliding: the spring holds what friction allows
  const M hold = Math::both(slide, st > 0.0);
  const V inv_st = (ft_abs * roll_abs) * inv_b;
  out.hx = Math::select(hold, -(ftx + ct * etx) * inv_st, hx);
  out.hy = Math::select(hold, -(fty + ct * ety) * inv_st, hy);
  out.hz = Math::select(hold, -(ftz + ct * etz) * inv_st, hz);
  out.fx = fn * nx + ftx, out.fy = fn * ny + fty, out.fz = fn * nz + ftz;
  // n x F_t: i takes -R_i of it, j -R_j (theory 5.3)
  out.cx = ny * ftz - nz * fty, out.cy = nz * ftx - nx * ftz, out.cz = nx * fty - ny * ftx;

  // rolling resistance about axes in the tangent plane
  out.tx = zero, out.ty = zero, out.tz = zero;
  if constexpr (Model == RollingModel::cdt) {
    // constant magnitude, opposing rolling; never more than stops it in one step
    const V stop = i_eff * inv_dt;
    const V k = Math::select(stop * stop * roll2 <= m_max * m_max, stop, m_max * (ft_abs * st_g) * inv_b);
    out.tx = -k * wrx, out.ty = -k * wry, out.tz = -k * wrz;
  } else if constexpr (Model == RollingModel::epsd) {
    // capped at the limit, optional dashpot below it
    const M at_limit = roll2 > m_max * m_max;
    const V cap = Math::select(at_limit, m_max * (ft_abs * st_g) * inv_b, one);
    mx *= cap, my *= cap, mz *= cap;
    out.mrx = mx, out.mry = my, out.mrz = mz;
    const V damp = c.rolling_damping > 0.0 ? Math::select(at_limit, zero, c.rolling_damping * 2.0 * Math::sqrt(i_eff * kr)) : zero;
    out.tx = mx - damp * wrx, out.ty = my - damp * wry, out.tz = mz - damp * wrz;
  }
  return out;
}

/// One vector of a pair batch's lanes (a single lane with LaneMath) from lane b: reads the
/// inputs, writes the springs, the force and both torques; returns the overlap over the
/// smaller diameter. sphere_i(c), sphere_j(c): value c (motion::kV ...) of the lanes'
/// spheres i and j.
/// Uniform: every sphere of the same radius, mass and inertia (SphereState::uniform_radius).
template <RollingModel Model, class Math, bool Uniform = false, class SphereI, class SphereJ>
[[gnu::always_inline]] inline typename Math::V pair_lanes(PairBatch& p, const PairConstants& c, int b, double dt, double inv_dt,
                                                         SphereI&& sphere_i, SphereJ&& sphere_j) {
  using V = typename Math::V;
  using M = typename Math::M;
  constexpr bool kRolling = Model != RollingModel::none;
  const V one = Math::splat(1.0);
  const auto at = [b](const double* a) __attribute__((always_inline)) { return Math::load(a + b); };
  // Square roots and divisions take the divider, several times the cost of a multiply
  // and not pipelined: the divisions of one stage share one reciprocal of their
  // product (stage A: the distance, the effective radius, mass and inertia, the
  // spring's rotation, the overlap ratio; stage B: the friction cap, the spring's hold
  // and the rolling cap), 8 divider operations a contact instead of 14.
  const V rx = at(p.rx), ry = at(p.ry), rz = at(p.rz);
  const V d2 = rx * rx + ry * ry + rz * rz;
  const V d = Math::sqrt(d2);
  const V ri = at(p.ri), rj = at(p.rj);
  const V overlap = ri + rj - d;
  using namespace motion;
  const V mi = sphere_i(kMass), mj = Uniform ? mi : sphere_j(kMass);
  const V ii = kRolling ? sphere_i(kInertia) : one;
  const V ij = kRolling && !Uniform ? sphere_j(kInertia) : ii;
  const V sr = ri + rj, sm = mi + mj, si = kRolling ? ii + ij : one;
  // tangential spring, to be turned into the current tangent plane with its length
  // kept: |h - (h.n) n|^2 d^2 = |h|^2 d^2 - (h.r)^2, known before n is
  const V hx = at(p.hx), hy = at(p.hy), hz = at(p.hz);
  const V hr = hx * rx + hy * ry + hz * rz;
  const V len2 = hx * hx + hy * hy + hz * hz;
  const V proj2_d2 = len2 * d2 - hr * hr;
  // a spring shorter than 1e-80 m is not turned (the product below must not underflow)
  const M turn = Math::both(hr != 0.0, proj2_d2 > 1e-160 * d2);
  const V pd = Math::select(turn, proj2_d2, one);
  // one reciprocal of the product of d, R_i + R_j, m_i + m_j, I_i + I_j, the spring's
  // projection and the smaller diameter: each by the product of the others
  const V dm = 2.0 * Math::min(ri, rj);
  V inv_d, r_eff, m_eff, i_eff, keep, overlap_ratio;
  if constexpr (Uniform) {
    // R* = R/2, m* = m/2, I* = I/2 exactly; one reciprocal of d, the spring's projection
    // and the diameter
    (void)sr, (void)sm, (void)si;
    const V up_p = d * pd;
    const V inv_a = Math::recip(up_p * dm);
    inv_d = inv_a * (pd * dm);
    r_eff = 0.5 * ri, m_eff = 0.5 * mi, i_eff = 0.5 * ii;
    keep = Math::select(turn, Math::sqrt(len2 * d2 * (d * dm) * inv_a), one);
    overlap_ratio = overlap * up_p * inv_a;
  } else {
    const V up_r = d * sr, up_m = up_r * sm, up_i = up_m * si, up_p = up_i * pd;  // products from the left
    const V dn_p = pd * dm, dn_i = si * dn_p, dn_m = sm * dn_i, dn_r = sr * dn_m;  // from the right
    const V inv_a = Math::recip(up_p * dm);
    inv_d = inv_a * dn_r;
    r_eff = ri * rj * (d * dn_m) * inv_a, m_eff = mi * mj * (up_r * dn_i) * inv_a;
    i_eff = ii * ij * (up_m * dn_p) * inv_a;
    keep = Math::select(turn, Math::sqrt(len2 * d2 * (up_i * dm) * inv_a), one);
    overlap_ratio = overlap * up_p * inv_a;
  }
  const V nx = rx * inv_d, ny = ry * inv_d, nz = rz * inv_d;
  const V wix = sphere_i(kW), wiy = sphere_i(kW + 1), wiz = sphere_i(kW + 2);
  const V wjx = sphere_j(kW), wjy = sphere_j(kW + 1), wjz = sphere_j(kW + 2);
  const V eix = wix + sphere_i(kDwEnd), eiy = wiy + sphere_i(kDwEnd + 1), eiz = wiz + sphere_i(kDwEnd + 2);
  const V ejx = wjx + sphere_j(kDwEnd), ejy = wjy + sphere_j(kDwEnd + 1), ejz = wjz + sphere_j(kDwEnd + 2);
  const V dvx = sphere_i(kV) - sphere_j(kV), dvy = sphere_i(kV + 1) - sphere_j(kV + 1), dvz = sphere_i(kV + 2) - sphere_j(kV + 2);
  const V dex = dvx + sphere_i(kDvEnd) - sphere_j(kDvEnd), dey = dvy + sphere_i(kDvEnd + 1) - sphere_j(kDvEnd + 1);
  const V dez = dvz + sphere_i(kDvEnd + 2) - sphere_j(kDvEnd + 2);
  // contact-point velocity of i relative to j: dv + w_i x (-R_i n) - w_j x (R_j n)
  const V vx = dvx - ri * (wiy * nz - wiz * ny) - rj * (wjy * nz - wjz * ny);
  const V vy = dvy - ri * (wiz * nx - wix * nz) - rj * (wjz * nx - wjx * nz);
  const V vz = dvz - ri * (wix * ny - wiy * nx) - rj * (wjx * ny - wjy * nx);
  const V ex = dex - ri * (eiy * nz - eiz * ny) - rj * (ejy * nz - ejz * ny);
  const V ey = dey - ri * (eiz * nx - eix * nz) - rj * (ejz * nx - ejx * nz);
  const V ez = dez - ri * (eix * ny - eiy * nx) - rj * (ejx * ny - ejy * nx);

  const V hn = hr * inv_d;
  constexpr bool epsd = Model == RollingModel::epsd;
  const V zero = Math::splat(0.0);
  const LawInputOf<V> in{nx, ny, nz, overlap, r_eff, m_eff, i_eff, vx, vy, vz, ex, ey, ez,
                         wix - wjx, wiy - wjy, wiz - wjz, hx, hy, hz, hn, keep,
                         epsd ? at(p.mrx) : zero, epsd ? at(p.mry) : zero, epsd ? at(p.mrz) : zero};
  const LawResultOf<V> out = contact_law<Model, Math>(c, in, dt, inv_dt);
  Math::store(p.hx + b, out.hx), Math::store(p.hy + b, out.hy), Math::store(p.hz + b, out.hz);
  if constexpr (epsd) Math::store(p.mrx + b, out.mrx), Math::store(p.mry + b, out.mry), Math::store(p.mrz + b, out.mrz);
  Math::store(p.fx + b, out.fx), Math::store(p.fy + b, out.fy), Math::store(p.fz + b, out.fz);
  Math::store(p.tix + b, out.tx - ri * out.cx), Math::store(p.tiy + b, out.ty - ri * out.cy);
  Math::store(p.tiz + b, out.tz - ri * out.cz);
  Math::store(p.tjx + b, -(rj * out.cx + out.tx)), Math::store(p.tjy + b, -(rj * out.cy + out.ty));
  Math::store(p.tjz + b, -(rj * out.cz + out.tz));
  return overlap_ratio;
}

/// Evaluate every contact of the batch (overlap > 0 for each: the caller filtered them);
/// returns the largest overlap over the smaller diameter of the pair (0 for none).
/// The lanes from count to the next multiple of kLanes are overwritten (padding).
/// OneType: all pairs have the constants s.constants[0], held in registers rather than
/// gathered contact by contact. Math: LaneMath (a loop the compiler vectorises) or a
/// vector of kLanes lanes (one type only).
template <RollingModel Model, bool OneType, class Math = LaneMath, bool Uniform = false>
[[gnu::always_inline]] inline double hertz_mindlin_batch(PairBatch& p, const SphereState& s, double dt, double inv_dt) {
  if (p.count == 0) return p.force2_max = 0.0;
  // The lanes up to the next multiple of 8 (the widest vector, AVX-512) get copies of the
  // first contact, so that the loop runs in the vector registers to its end instead of a
  // scalar remainder of up to 7 contacts (a quarter of the kernel's samples in a bed,
  // though padded lanes cost about as much: the same speed). Their outputs are not read.
  const int count = (p.count + PairBatch::kLanes - 1) / PairBatch::kLanes * PairBatch::kLanes;
  for (int b = p.count; b < count; ++b) {
    p.rx[b] = p.rx[0], p.ry[b] = p.ry[0], p.rz[b] = p.rz[0], p.ri[b] = p.ri[0], p.rj[b] = p.rj[0];
    p.slot_i[b] = p.slot_i[0], p.slot_j[b] = p.slot_j[0], p.entry[b] = p.entry[0], p.pair[b] = p.pair[0];
    p.hx[b] = p.hx[0], p.hy[b] = p.hy[0], p.hz[b] = p.hz[0];
    if constexpr (Model == RollingModel::epsd) p.mrx[b] = p.mrx[0], p.mry[b] = p.mry[0], p.mrz[b] = p.mrz[0];
  }
  const PairConstants first = s.constants[0];
  if constexpr (Math::kLanes == 1) {
    static_assert(PairBatch::kLanes % 4 == 0 && motion::kStride == 8);
    for (int b = 0; b < count; b += 4) {
      transpose_motion(s, p.slot_i, b, p.motion_i);
      transpose_motion(s, p.slot_j, b, p.motion_j);
    }
    double overlap_ratio = 0.0, force2 = 0.0;
#pragma omp simd reduction(max : overlap_ratio, force2)
    for (int b = 0; b < count; ++b) {
      const PairConstants& c = OneType ? first : s.constants[p.pair[b]];
      const auto sphere_i = [&](std::size_t v) __attribute__((always_inline)) { return p.motion_i[v][b]; };
      const auto sphere_j = [&](std::size_t v) __attribute__((always_inline)) { return p.motion_j[v][b]; };
      overlap_ratio = std::max(overlap_ratio, pair_lanes<Model, Math>(p, c, b, dt, inv_dt, sphere_i, sphere_j));
      force2 = std::max(force2, p.fx[b] * p.fx[b] + p.fy[b] * p.fy[b] + p.fz[b] * p.fz[b]);
    }
    p.force2_max = force2;
    return overlap_ratio;
  } else {
    // the spheres' values gathered where they are (Math::sphere_values), not transposed
    static_assert(OneType && PairBatch::kLanes % Math::kLanes == 0);
    static_assert(!Uniform || Math::kLanes > 1, "(the portable kernel keeps to the general law)");
    typename Math::V overlap_ratio = Math::splat(0.0), force2 = Math::splat(0.0);
    for (int b = 0; b < count; b += Math::kLanes) {
      const auto sphere_i = Math::sphere_values(s, p.slot_i + b, p.ri + b), sphere_j = Math::sphere_values(s, p.slot_j + b, p.rj + b);
      overlap_ratio = Math::max(overlap_ratio, pair_lanes<Model, Math, Uniform>(p, first, b, dt, inv_dt, sphere_i, sphere_j));
      const typename Math::V fx = Math::load(p.fx + b), fy = Math::load(p.fy + b), fz = Math::load(p.fz + b);
      force2 = Math::max(force2, fx * fx + fy * fy + fz * fz);
    }
    p.force2_max = Math::largest(force2);
    return Math::largest(overlap_ratio);
  }
}

/// Sphere-wall contacts in batches: the force loop finds each contact's geometry
/// (wall_contact(), scalar: one wall kind or another) and collects it here with the
/// sphere's slot and its springs; the kernel transposes the spheres' motion records and
/// evaluates the contact law for all in one vectorised loop, a wall being a partner of
/// infinite radius and mass at rest in rotation that moves with its surface velocity
/// (R* = R_i, m* = m_i, I* = I_i); the force loop adds the forces to the spheres and
/// their reactions to the walls' loads, and writes the springs back.
struct WallBatch {
  static constexpr int kSize = PairBatch::kSize;
  static constexpr int kLanes = PairBatch::kLanes;
  int count = 0;
  double force2_max = 0.0;  ///< written by the kernel, as PairBatch's
  // inputs, written by the force loop
  alignas(64) double nx[kSize], ny[kSize], nz[kSize];  ///< unit normal, from the wall to the sphere
  alignas(64) double overlap[kSize], radius[kSize];
  alignas(64) double ux[kSize], uy[kSize], uz[kSize];  ///< the wall's surface velocity at the contact
  alignas(64) std::size_t slot[kSize];
  alignas(64) std::size_t type[kSize];  ///< the sphere's type: its constants with the walls
  // the springs: read, and overwritten with their new values
  alignas(64) double hx[kSize], hy[kSize], hz[kSize], mrx[kSize], mry[kSize], mrz[kSize];
  alignas(64) double motion[motion::kValues][kSize];  ///< the sphere's, transposed
  // outputs: the force on the sphere, its torque, and of that the rolling torque (the
  // wall's load takes its negative)
  alignas(64) double fx[kSize], fy[kSize], fz[kSize], tx[kSize], ty[kSize], tz[kSize];
  alignas(64) double rollx[kSize], rolly[kSize], rollz[kSize];
  // for the caller alone: the wall, where the springs go back, and the contact point
  // from the wall's point (the moment of the wall's load)
  int wall[kSize];
  double* springs[kSize];
  double armx[kSize], army[kSize], armz[kSize];
};

/// Evaluate every contact of the wall batch (overlap > 0 for each). constants: per
/// sphere type, with the walls; OneType: constants[0] for all, held in registers.
template <RollingModel Model, bool OneType>
[[gnu::always_inline]] inline void hertz_mindlin_wall_batch(WallBatch& p, const SphereState& s, const PairConstants* constants,
                                                            double dt, double inv_dt) {
  if (p.count == 0) {
    p.force2_max = 0.0;
    return;
  }
  // padded with copies of the first contact to whole vectors (as the pairs' batch)
  const int count = (p.count + WallBatch::kLanes - 1) / WallBatch::kLanes * WallBatch::kLanes;
  for (int b = p.count; b < count; ++b) {
    p.nx[b] = p.nx[0], p.ny[b] = p.ny[0], p.nz[b] = p.nz[0], p.overlap[b] = p.overlap[0], p.radius[b] = p.radius[0];
    p.ux[b] = p.ux[0], p.uy[b] = p.uy[0], p.uz[b] = p.uz[0], p.slot[b] = p.slot[0], p.type[b] = p.type[0];
    p.hx[b] = p.hx[0], p.hy[b] = p.hy[0], p.hz[b] = p.hz[0], p.mrx[b] = p.mrx[0], p.mry[b] = p.mry[0], p.mrz[b] = p.mrz[0];
  }
  for (int b = 0; b < count; b += 4) transpose_motion(s, p.slot, b, p.motion);
  const PairConstants first = constants[0];
  double force2 = 0.0;
#pragma omp simd reduction(max : force2)
  for (int b = 0; b < count; ++b) {
    const PairConstants& c = OneType ? first : constants[p.type[b]];
    using namespace motion;
    const auto& a = p.motion;  // [value][lane]
    const double nx = p.nx[b], ny = p.ny[b], nz = p.nz[b], ri = p.radius[b];
    const double hx = p.hx[b], hy = p.hy[b], hz = p.hz[b];
    // the tangential spring turned into the tangent plane, its length kept (springs
    // shorter than 1e-80 m are not turned, as between spheres)
    const double hn = hx * nx + hy * ny + hz * nz;
    const double len2 = hx * hx + hy * hy + hz * hz, proj2 = len2 - hn * hn;
    const bool turn = (hn != 0.0) & (proj2 > 1e-160);
    const double keep = turn ? std::sqrt(len2 / (turn ? proj2 : 1.0)) : 1.0;
    const double wx = a[kW][b], wy = a[kW + 1][b], wz = a[kW + 2][b];
    const double eix = wx + a[kDwEnd][b], eiy = wy + a[kDwEnd + 1][b], eiz = wz + a[kDwEnd + 2][b];
    // contact-point velocity relative to the wall's surface: v + w x (-R_i n) - u
    const double vx = a[kV][b] - ri * (wy * nz - wz * ny) - p.ux[b];
    const double vy = a[kV + 1][b] - ri * (wz * nx - wx * nz) - p.uy[b];
    const double vz = a[kV + 2][b] - ri * (wx * ny - wy * nx) - p.uz[b];
    const double ex = a[kV][b] + a[kDvEnd][b] - ri * (eiy * nz - eiz * ny) - p.ux[b];
    const double ey = a[kV + 1][b] + a[kDvEnd + 1][b] - ri * (eiz * nx - eix * nz) - p.uy[b];
    const double ez = a[kV + 2][b] + a[kDvEnd + 2][b] - ri * (eix * ny - eiy * nx) - p.uz[b];
    const double i_eff = Model != RollingModel::none ? a[kInertia][b] : 1.0;
    const LawInput in{nx, ny, nz, p.overlap[b], ri, a[kMass][b], i_eff, vx, vy, vz, ex, ey, ez, wx, wy, wz,
                      hx, hy, hz, hn, keep, p.mrx[b], p.mry[b], p.mrz[b]};
    const LawResult out = contact_law<Model>(c, in, dt, inv_dt);
    p.hx[b] = out.hx, p.hy[b] = out.hy, p.hz[b] = out.hz;
    if constexpr (Model == RollingModel::epsd) p.mrx[b] = out.mrx, p.mry[b] = out.mry, p.mrz[b] = out.mrz;
    p.fx[b] = out.fx, p.fy[b] = out.fy, p.fz[b] = out.fz;
    p.tx[b] = out.tx - ri * out.cx, p.ty[b] = out.ty - ri * out.cy, p.tz[b] = out.tz - ri * out.cz;
    p.rollx[b] = out.tx, p.rolly[b] = out.ty, p.rollz[b] = out.tz;
    force2 = std::max(force2, out.fx * out.fx + out.fy * out.fy + out.fz * out.fz);
  }
  p.force2_max = force2;
}

}  // namespace demvof::dem
