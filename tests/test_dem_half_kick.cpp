// The half kicks (half_kick.hpp): the AVX-512 code gives the portable code's state and
// sums bit for bit; the second kick's forecast is the next first kick's speed; the first
// kick done ahead of the rows (DriftAhead) is the first kick over the whole range. The
// engine's runs with the first kick in the force loop and before it are held together
// in test_dem_contact.cpp (DemNeighbors.TheFirstKickInTheForceLoopGivesTheSameRunBitForBit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "common/aligned_allocator.hpp"
#include "dem/contact_batch.hpp"
#include "dem/cpu_features.hpp"
#include "dem/half_kick.hpp"

using namespace demvof;
using namespace demvof::dem;

namespace {

constexpr double kHalfDt = 2.5e-6, kDt = 5e-6;

// Spheres with random state and forces, their build positions a little off the present
// ones: about a tenth beyond half the skin by the end of a drift.
struct Spheres {
  std::vector<double> x, v, w, f, t, mass, inertia, x0;
  std::vector<double, AlignedAllocator<double>> motion;
  HalfKick kick;

  Spheres(std::size_t n, bool periodic, bool listed = true) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double r = 1e-3 * (1.0 + 0.2 * u(rng)), m = 1200.0 * 4.0 / 3.0 * M_PI * r * r * r;
      mass.push_back(m), inertia.push_back(0.4 * m * r * r);
      for (int c = 0; c < 3; ++c) {
        x.push_back(0.01 * (1.0 + u(rng)));
        v.push_back(0.3 * u(rng)), w.push_back(50.0 * u(rng));
        f.push_back(m * 9.81 * 3.0 * u(rng)), t.push_back(m * r * 9.81 * u(rng));
        x0.push_back(x.back() + 1e-4 * u(rng));  // within (1e-4 sqrt 3): about 1e-4
      }
    }
    motion.assign(motion::kStride * n, -1.0);
    kick.x = x.data(), kick.v = v.data(), kick.w = w.data(), kick.f = f.data(), kick.t = t.data();
    kick.mass = mass.data(), kick.inertia = inertia.data(), kick.motion = motion.data();
    if (listed) kick.x_at_build = x0.data();
    kick.moved_limit2 = 0.25 * 2.5e-4 * 2.5e-4;  // skin 2.5e-4: half the skin 1.25e-4
    if (periodic) kick.box.on = {true, false, true}, kick.box.length = {0.015, 1.0, 0.015};
  }
  std::vector<double> state() const {
    std::vector<double> s;
    for (const auto* a : {&x, &v, &w}) s.insert(s.end(), a->begin(), a->end());
    s.insert(s.end(), motion.begin(), motion.end());
    return s;
  }
};

std::size_t differing(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return a.size() + b.size();
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) n += std::memcmp(&a[k], &b[k], sizeof(double)) != 0;
  return n;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

}  // namespace

TEST(DemHalfKick, TheVectorKicksGiveThePortableKicksBitForBit) {
  if (!has_avx512()) GTEST_SKIP() << "no AVX-512 here: the portable kicks are the only ones";
  // 203 spheres: whole vectors and a remainder; from slot 0, 5 and 16
  for (bool periodic : {false, true})
    for (bool listed : {false, true})
      for (KickPart part : {KickPart::first, KickPart::second, KickPart::second_forecast, KickPart::both})
        for (std::size_t lo : {std::size_t{0}, std::size_t{5}, std::size_t{16}}) {
          Spheres a(203, periodic, listed), b(203, periodic, listed);
          const DriftSums sa = half_kick_portable(a.kick, lo, 203, kHalfDt, kDt, part);
          const DriftSums sb = half_kick(b.kick, lo, 203, kHalfDt, kDt, part);
          const std::string what = std::string(periodic ? "periodic" : "box") + (listed ? ", listed" : "") + ", part " +
                                   std::to_string(static_cast<int>(part)) + ", from " + std::to_string(lo);
          EXPECT_EQ(differing(a.state(), b.state()), 0u) << what;
          EXPECT_EQ(sa.moved, sb.moved) << what;
          EXPECT_TRUE(same_bits(sa.v2_max, sb.v2_max)) << what << ": " << sa.v2_max << " vs " << sb.v2_max;
          EXPECT_TRUE(same_bits(sa.r2_max, sb.r2_max)) << what << ": " << sa.r2_max << " vs " << sb.r2_max;
        }
}

TEST(DemHalfKick, SpheresOfOneMassNeedNotBeRead) {
  // Where every sphere has one mass and inertia (HalfKick::uniform_mass: the engine's
  // spheres of one radius), the vector code takes them once, not from the arrays (here
  // poisoned where it reads them): the portable code's bits, reading them
  if (!has_avx512()) GTEST_SKIP() << "no AVX-512 here: the portable kicks are the only ones";
  for (KickPart part : {KickPart::first, KickPart::second, KickPart::second_forecast, KickPart::both}) {
    Spheres a(203, false), b(203, false);
    for (Spheres* s : {&a, &b})
      for (std::size_t i = 0; i < 203; ++i) s->mass[i] = a.mass[0], s->inertia[i] = a.inertia[0];
    b.kick.uniform_mass = b.mass[0], b.kick.uniform_inertia = b.inertia[0];
    std::vector<double> poisoned_mass(203, std::nan("")), poisoned_inertia(203, std::nan(""));
    for (std::size_t i = 200; i < 203; ++i) poisoned_mass[i] = b.mass[0], poisoned_inertia[i] = b.inertia[0];  // (the plain tail reads them)
    b.kick.mass = poisoned_mass.data(), b.kick.inertia = poisoned_inertia.data();
    const DriftSums sa = half_kick_portable(a.kick, 0, 203, kHalfDt, kDt, part);
    const DriftSums sb = half_kick(b.kick, 0, 203, kHalfDt, kDt, part);
    EXPECT_EQ(differing(a.state(), b.state()), 0u) << "part " << static_cast<int>(part);
    EXPECT_TRUE(same_bits(sa.v2_max, sb.v2_max)) << "part " << static_cast<int>(part);
  }
}

TEST(DemHalfKick, TheKicksAreVelocityVerletsHalfSteps) {
  // v += h F / m, w += h T / I; the first also drifts x += dt v with the new v and
  // records that half step and the mass and inertia; the second leaves x alone
  Spheres s(40, false), before(40, false);
  const DriftSums first = half_kick(s.kick, 0, 40, kHalfDt, kDt, KickPart::first);
  double v2_max = 0.0;
  int beyond = 0;
  for (std::size_t i = 0; i < 40; ++i) {
    double v2 = 0.0, r2 = 0.0;
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t k = 3 * i + c;
      const double dv = kHalfDt * before.f[k] / before.mass[i], dw = kHalfDt * before.t[k] / before.inertia[i];
      EXPECT_NEAR(s.v[k], before.v[k] + dv, 1e-15 * std::abs(before.v[k]) + 1e-15 * std::abs(dv));
      EXPECT_NEAR(s.w[k], before.w[k] + dw, 1e-15 * std::abs(before.w[k]) + 1e-15 * std::abs(dw));
      EXPECT_NEAR(s.x[k], before.x[k] + kDt * s.v[k], 1e-15 * std::abs(before.x[k]));
      EXPECT_NEAR(s.motion[motion::kStride * i + motion::kRecordDvEnd + c], dv, 1e-15 * std::abs(dv));
      EXPECT_NEAR(s.motion[motion::kStride * i + motion::kRecordDwEnd + c], dw, 1e-15 * std::abs(dw));
      v2 += s.v[k] * s.v[k];
      r2 += (s.x[k] - s.x0[k]) * (s.x[k] - s.x0[k]);
    }
    EXPECT_EQ(s.motion[motion::kStride * i + motion::kRecordMass], s.mass[i]);
    EXPECT_EQ(s.motion[motion::kStride * i + motion::kRecordInertia], s.inertia[i]);
    v2_max = std::max(v2_max, v2);
    beyond += r2 > s.kick.moved_limit2;
  }
  EXPECT_NEAR(first.v2_max, v2_max, 1e-14 * v2_max);
  EXPECT_TRUE(first.moved);
  // the scene has both: spheres beyond half the skin and within it
  EXPECT_GT(beyond, 0);
  EXPECT_LT(beyond, 40);
  Spheres second(40, false);
  const std::vector<double> x = second.x;
  half_kick(second.kick, 0, 40, kHalfDt, kDt, KickPart::second);
  EXPECT_EQ(second.x, x);
  EXPECT_EQ(second.v, s.v);
}

TEST(DemHalfKick, BothKicksInOnePassAreTheSecondThenTheFirstBitForBit) {
  // KickPart::both (Engine::run: the last step's second half kick in this step's force
  // loop): the two kicks with the same forces, one after the other, on the vector and
  // the portable code, from slot 0 and 5; the same largest speed as that first kick
  for (bool periodic : {false, true})
    for (std::size_t lo : {std::size_t{0}, std::size_t{5}}) {
      Spheres one(203, periodic, false), two(203, periodic, false), plain(203, periodic, false);
      const DriftSums both = half_kick(one.kick, lo, 203, kHalfDt, kDt, KickPart::both);
      const DriftSums portable = half_kick_portable(plain.kick, lo, 203, kHalfDt, kDt, KickPart::both);
      half_kick(two.kick, lo, 203, kHalfDt, kDt, KickPart::second);
      const DriftSums first = half_kick(two.kick, lo, 203, kHalfDt, kDt, KickPart::first);
      const std::string what = std::string(periodic ? "periodic" : "box") + ", from " + std::to_string(lo);
      EXPECT_EQ(differing(one.state(), two.state()), 0u) << what;
      EXPECT_EQ(differing(plain.state(), two.state()), 0u) << what;
      EXPECT_TRUE(same_bits(both.v2_max, first.v2_max)) << what;
      EXPECT_TRUE(same_bits(portable.v2_max, first.v2_max)) << what;
      // and not a single kick: the velocities moved by two half steps
      Spheres single(203, periodic, false);
      half_kick(single.kick, lo, 203, kHalfDt, kDt, KickPart::first);
      EXPECT_GT(differing(single.state(), one.state()), 203u) << what;
    }
}

TEST(DemHalfKick, TheForecastIsTheNextFirstKickBitForBit) {
  // the second half kick's forecast of the largest speed, with the same forces and dt,
  // against the next first kick's, which also gives the largest distance from the build
  for (bool periodic : {false, true}) {
    Spheres s(203, periodic);
    const DriftSums forecast = half_kick(s.kick, 0, 203, kHalfDt, kDt, KickPart::second_forecast);
    const DriftSums first = half_kick(s.kick, 0, 203, kHalfDt, kDt, KickPart::first);
    EXPECT_TRUE(same_bits(forecast.v2_max, first.v2_max)) << forecast.v2_max << " vs " << first.v2_max;
    EXPECT_GT(first.v2_max, 0.0);
    EXPECT_FALSE(forecast.moved);
    EXPECT_EQ(forecast.r2_max, 0.0);
    // the distance: the largest of the spheres', and beyond half the skin here
    double r2_max = 0.0;
    for (std::size_t i = 0; i < 203; ++i) {
      double r[3] = {s.x[3 * i] - s.x0[3 * i], s.x[3 * i + 1] - s.x0[3 * i + 1], s.x[3 * i + 2] - s.x0[3 * i + 2]};
      s.kick.box.nearest_image(r);
      r2_max = std::max(r2_max, r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    }
    EXPECT_TRUE(same_bits(first.r2_max, r2_max)) << first.r2_max << " vs " << r2_max;
    EXPECT_TRUE(first.moved);
    EXPECT_GT(first.r2_max, s.kick.moved_limit2);
  }
}

TEST(DemHalfKick, AheadOfTheRowsTheFirstKickMovesEachSlotOnce) {
  // DriftAhead, reached row by row downwards from the top of a chunk [20, 203), with
  // some slots moved before the loop (other threads' rows read them; one at the chunk's
  // top, two side by side, one at its floor), leaves the state of one first kick over
  // the chunk (positions wrapped), bit for bit, and the slots below it alone
  for (bool periodic : {false, true}) {
    Spheres whole(203, periodic, false), ahead_of_rows(203, periodic, false);
    half_kick(whole.kick, 20, 203, kHalfDt, kDt, KickPart::first);
    if (periodic)
      for (std::size_t i = 20; i < 203; ++i) whole.kick.box.wrap(&whole.x[3 * i]);
    DriftAhead ahead;
    ahead.kick = ahead_of_rows.kick;
    ahead.half_dt = kHalfDt, ahead.dt = kDt, ahead.wrap = periodic, ahead.box = ahead_of_rows.kick.box;
    const std::vector<std::size_t> early = {20, 50, 51, 77, 130, 202};
    for (std::size_t e : early) ahead.move(e, e + 1);
    ahead.early = early.data(), ahead.early_left = early.size();
    ahead.floor = 20, ahead.done = 203;
    for (std::size_t i = 203; i-- > 0;) ahead.reach(i);
    EXPECT_EQ(ahead.done, 20u);
    EXPECT_EQ(ahead.early_left, 0u);
    EXPECT_EQ(differing(whole.state(), ahead_of_rows.state()), 0u) << (periodic ? "periodic" : "box");
  }
}
