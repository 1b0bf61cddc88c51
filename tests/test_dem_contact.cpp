// DEM contact physics against analytic results: restitution, Hertz contact time,
// sliding-to-rolling (5/7), rolling resistance stopping distance, energy conservation,
// and the surface velocity of moving and rotating walls (a sphere on a belt ends rolling
// at 2/7 of the belt speed).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>
#include <cstdio>
#include <random>

#include "dem/contact_batch.hpp"
#include "dem/contact_kernel_avx512.hpp"
#include "dem/dem_engine.hpp"
#include "dem/insertion.hpp"

#include <omp.h>

using namespace demvof;
using namespace demvof::dem;

namespace {
constexpr double kR = 1e-3;  // sphere radius, m

EngineSettings settings(double e, double mu, double mu_r, RollingModel rm = RollingModel::cdt) {
  EngineSettings s;
  s.particle = {2500.0, 1e7, 0.25};
  s.wall = {2500.0, 7e10, 0.3};
  s.particle_particle = {e, mu, mu_r};
  s.particle_wall = {e, mu, mu_r};
  s.rolling_model = rm;
  s.gravity = Vec3::Zero();
  return s;
}

/// The five walls of an open box 0.03 m square (no lid).
void add_open_box(Engine& eng) {
  for (int a = 0; a < 3; ++a) {
    Wall lo, hi;
    lo.point = Vec3::Zero(), lo.normal = Vec3::Unit(a);
    hi.point = Vec3(0.03, 0.03, 0.06), hi.normal = -Vec3::Unit(a);
    eng.add_wall(lo);
    if (a < 2) eng.add_wall(hi);
  }
}

/// 1500 spheres thrown down into the open box at 0.5 m/s and run for 1500 steps of a
/// tenth of the Rayleigh time; returns that step.
double pour_into_open_box(Engine& eng) {
  RandomFillSpec fill;
  fill.radius = kR, fill.lower = Vec3::Constant(1.05 * kR), fill.upper = Vec3(0.03 - 1.05 * kR, 0.03 - 1.05 * kR, 0.03);
  fill.count = 1500, fill.seed = 11;
  const auto x = random_fill_positions(fill);
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], kR, static_cast<double>(i), 0, Vec3(0, 0, -0.5));
  const double dt = 0.1 * eng.rayleigh_time();
  eng.prepare(dt);
  eng.run(1500, dt);
  return dt;
}

Wall floor_wall() {
  Wall w;
  w.point = Vec3::Zero();
  w.normal = Vec3::UnitZ();
  return w;
}

double vz(const Engine& e, std::size_t i) { return e.particles().v[3 * i + 2]; }

// Drop a sphere onto the floor at 1 m/s from `gap` above it (the contact then starts at
// some phase of a step); return rebound speed / impact speed.
double wall_restitution(double e_in, double dt_fraction, double gap = 1e-7) {
  Engine eng(settings(e_in, 0.0, 0.0));
  eng.add_wall(floor_wall());
  eng.add(Vec3(0, 0, kR + gap), kR, 0, 0, Vec3(0, 0, -1.0));
  const double dt = dt_fraction * eng.rayleigh_time();
  eng.prepare(dt);
  bool touched = false;
  for (int s = 0; s < 1000000; ++s) {
    eng.step(dt);
    touched = touched || eng.stats().wall_contacts > 0;
    if (touched && eng.stats().wall_contacts == 0) break;
  }
  return vz(eng, 0) / 1.0;
}

// Two spheres approaching at 1 m/s from `gap` apart; their separation speed / 1 m/s.
double pair_restitution(double e_in, double dt_fraction, double gap) {
  Engine eng(settings(e_in, 0.3, 0.0));
  eng.add(Vec3(-kR - 0.5 * gap, 0, 0), kR, 0, 0, Vec3(0.5, 0, 0));
  eng.add(Vec3(kR + 0.5 * gap, 0, 0), kR, 1, 0, Vec3(-0.5, 0, 0));
  const double dt = dt_fraction * eng.rayleigh_time();
  eng.prepare(dt);
  bool touched = false;
  for (int s = 0; s < 100000; ++s) {
    eng.step(dt);
    touched = touched || eng.stats().contacts > 0;
    if (touched && eng.stats().contacts == 0) break;
  }
  const auto& p = eng.particles();
  const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
  return p.v[3 * b] - p.v[3 * a];  // > 0: separating
}

// The arrival phase: 12 starting gaps spread over one step of travel at 1 m/s.
template <class F>
void over_arrival_phases(double dt_fraction, F&& check) {
  Engine probe(settings(0.5, 0.0, 0.0));
  probe.add(Vec3::Zero(), kR, 0, 0);
  const double dt = dt_fraction * probe.rayleigh_time();
  for (int k = 0; k < 12; ++k) check(1e-9 + dt * 1.0 * k / 12.0);
}
}  // namespace

TEST(DemContact, DampingMapsToTheInputRestitution) {
  for (double e : {0.2, 0.5, 0.9}) EXPECT_NEAR(restitution_for_damping(damping_for_restitution(e)), e, 1e-6);
  EXPECT_EQ(damping_for_restitution(1.0), 0.0);
}

TEST(DemContact, SphereOnWallRestitutionWithinTwoPercentAtEveryArrivalPhase) {
  // at the default step for each restitution (0.1 T_R, 0.05 T_R below e = 0.5) and at
  // half of it; a stiff wall (7e10 Pa) makes this the shortest contact of the suite
  for (double e : {0.2, 0.5, 0.9})
    for (double frac : {Engine::default_rayleigh_fraction(e), 0.5 * Engine::default_rayleigh_fraction(e)})
      over_arrival_phases(frac, [&](double gap) {
        EXPECT_NEAR(wall_restitution(e, frac, gap), e, 0.02 * e) << "e = " << e << ", dt = " << frac << " T_R, gap " << gap;
      });
  // the reason for the smaller default below e = 0.5: at 0.1 T_R e = 0.2 comes out
  // more than 2 % off at some phase (the dashpot switches on within a step)
  double worst = 0.0;
  over_arrival_phases(0.1, [&](double gap) { worst = std::max(worst, std::abs(wall_restitution(0.2, 0.1, gap) - 0.2) / 0.2); });
  EXPECT_GT(worst, 0.02);
}

TEST(DemContact, TwoSpheresRestitutionWithinTwoPercentAtEveryArrivalPhase) {
  for (double e : {0.2, 0.5, 0.9}) {
    const double frac = Engine::default_rayleigh_fraction(e);
    over_arrival_phases(frac, [&](double gap) {
      EXPECT_NEAR(pair_restitution(e, frac, gap), e, 0.02 * e) << "e = " << e << ", gap " << gap;
    });
  }
}

TEST(DemContact, SpheresWhoseMassesWereChangedKeepTheirRestitution) {
  // The AVX-512 kernel computes mass and inertia from the radii where every sphere's are
  // add()'s (found at each build); a mass changed since, through the writable
  // particles(), must be the one the dashpot sees: with the radii's masses (a third of
  // sphere 1's here) the restitution comes out 14 % high.
  Engine eng(settings(0.5, 0.3, 0.0));
  eng.add(Vec3(-kR - 5e-8, 0, 0), kR, 0, 0, Vec3(0.5, 0, 0));
  eng.add(Vec3(kR + 5e-8, 0, 0), kR, 1, 0, Vec3(-0.5, 0, 0));
  const double dt = Engine::default_rayleigh_fraction(0.5) * eng.rayleigh_time();
  eng.prepare(dt);
  auto& p = eng.particles();
  p.mass[1] *= 3.0, p.inertia[1] *= 3.0;
  const double momentum = p.mass[0] * p.v[0] + p.mass[1] * p.v[3];
  bool touched = false;
  for (int s = 0; s < 100000; ++s) {
    eng.step(dt);
    touched = touched || eng.stats().contacts > 0;
    if (touched && eng.stats().contacts == 0) break;
  }
  ASSERT_TRUE(touched);
  const auto& q = std::as_const(eng).particles();
  EXPECT_NEAR(q.v[3] - q.v[0], 0.5, 0.02 * 0.5);
  EXPECT_NEAR(q.mass[0] * q.v[0] + q.mass[1] * q.v[3], momentum, 1e-12 * std::abs(q.mass[0] * 0.5));
}

TEST(DemContact, HertzContactDurationWithinTwoPercent) {
  Engine eng(settings(1.0, 0.0, 0.0));
  eng.add_wall(floor_wall());
  const double v0 = 0.8;
  eng.add(Vec3(0, 0, kR), kR, 0, 0, Vec3(0, 0, -v0));
  const double dt = 0.02 * eng.rayleigh_time();
  eng.prepare(dt);
  long in_contact = 0;
  for (int s = 0; s < 1000000; ++s) {
    eng.step(dt);
    if (eng.particles().x[2] < kR) ++in_contact;
    else if (in_contact > 0) break;
  }
  const double m = eng.particles().mass[0];
  const double tc = hertz_contact_duration(m, kR, eng.wall_constants().e_eff, v0);
  EXPECT_NEAR(static_cast<double>(in_contact) * dt, tc, 0.02 * tc);
}

namespace {
// A sphere resting on the floor under gravity (placed at its static overlap).
Engine resting_sphere(double mu, double mu_r, RollingModel rm, const Vec3& v0, const Vec3& w0,
                      const Vec3& floor_velocity = Vec3::Zero()) {
  EngineSettings s = settings(0.5, mu, mu_r, rm);
  s.gravity = Vec3(0, 0, -9.81);
  Engine eng(s);
  Wall w = floor_wall();
  w.velocity = floor_velocity;
  eng.add_wall(w);
  const double m = s.particle.density * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double e_eff = effective_youngs(s.particle, s.wall);
  const double overlap = std::pow(m * 9.81 / (4.0 / 3.0 * e_eff * std::sqrt(kR)), 2.0 / 3.0);
  eng.add(Vec3(0, 0, kR - overlap), kR, 0, 0, v0);
  for (int d = 0; d < 3; ++d) eng.particles().w[d] = w0[d];
  return eng;
}
}  // namespace

TEST(DemContact, SlidingSphereEndsRollingAtFiveSevenths) {
  const double v0 = 0.3, mu = 0.3;
  Engine eng = resting_sphere(mu, 0.0, RollingModel::none, Vec3(v0, 0, 0), Vec3::Zero());
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  const double t_slip = 2.0 * v0 / (7.0 * mu * 9.81);  // slip ends after this time
  for (double t = 0; t < 2.0 * t_slip; t += dt) eng.step(dt);
  const auto& p = eng.particles();
  EXPECT_NEAR(p.v[0], 5.0 / 7.0 * v0, 0.01 * v0);
  EXPECT_NEAR(p.w[1] * kR, p.v[0], 0.01 * v0);  // rolling without slip: w_y R = v_x
}

TEST(DemContact, RollingResistanceStopsWhereTheModelPredicts) {
  // CDT: torque mu_r R N opposes rolling; a rolling sphere decelerates at 5/7 mu_r g and
  // stops after v0^2 / (2 * 5/7 mu_r g).
  const double v0 = 0.2, mu_r = 0.05;
  Engine eng = resting_sphere(0.5, mu_r, RollingModel::cdt, Vec3(v0, 0, 0), Vec3(0, v0 / kR, 0));
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  const double a = 5.0 / 7.0 * mu_r * 9.81, t_stop = v0 / a, s_stop = v0 * v0 / (2 * a);
  for (double t = 0; t < 1.3 * t_stop; t += dt) eng.step(dt);
  const auto& p = eng.particles();
  EXPECT_NEAR(p.x[0], s_stop, 0.02 * s_stop);
  EXPECT_LT(std::abs(p.v[0]), 0.01 * v0);  // at rest, not rolling back
}

TEST(DemContact, EpsdRollingResistanceBringsTheSphereToRest) {
  // EPSD: the spring torque saturates at mu_r R* N while rolling, so the deceleration
  // matches CDT's (5/7 mu_r g) up to the spring's elastic rebound at the stop.
  const double v0 = 0.2, mu_r = 0.05;
  Engine eng = resting_sphere(0.5, mu_r, RollingModel::epsd, Vec3(v0, 0, 0), Vec3(0, v0 / kR, 0));
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  const double a = 5.0 / 7.0 * mu_r * 9.81, t_stop = v0 / a, s_stop = v0 * v0 / (2 * a);
  for (double t = 0; t < 1.3 * t_stop; t += dt) eng.step(dt);
  EXPECT_NEAR(eng.particles().x[0], s_stop, 0.03 * s_stop);
  EXPECT_LT(std::abs(eng.particles().v[0]), 0.02 * v0);
}

namespace {
// 27 spheres with random velocities in a closed box, e = 1, no friction, no gravity.
// Returns the largest relative energy error over 1e5 steps, sampled at the instants when
// no contact is active (energy is then all kinetic: the in-contact fluctuation of the
// Verlet shadow energy is excluded, the accumulated drift is not), and counts collisions.
double energy_drift(double rayleigh_fraction, long& collisions) {
  Engine eng(settings(1.0, 0.0, 0.0));
  const double L = 12 * kR;
  for (int a = 0; a < 3; ++a) {
    Wall w;
    w.point = Vec3::Zero();
    w.normal = Vec3::Unit(a);
    eng.add_wall(w);
    w.point = Vec3::Constant(L);
    w.normal = -Vec3::Unit(a);
    eng.add_wall(w);
  }
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  int id = 0;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        eng.add(Vec3(2 * kR + 4 * kR * i, 2 * kR + 4 * kR * j, 2 * kR + 4 * kR * k), kR, id++, 0,
                Vec3(u(rng), u(rng), u(rng)));
  const double dt = rayleigh_fraction * eng.rayleigh_time();
  eng.prepare(dt);
  const double e0 = eng.kinetic_energy();
  double worst = 0.0;
  collisions = 0;
  for (int s = 0; s < 100000; ++s) {
    eng.step(dt);
    const bool touching = eng.stats().contacts + eng.stats().wall_contacts > 0;
    collisions += touching;
    if (!touching) worst = std::max(worst, std::abs(eng.kinetic_energy() - e0) / e0);
  }
  return worst;
}
}  // namespace

TEST(DemContact, EnergyIsConservedWithoutDissipation) {
  // Velocity Verlet is second order: the energy error of a collision falls as dt^2, and
  // 1e5 steps hold half the collisions when dt halves, so the drift over 1e5 steps falls
  // ~8x. The gas is chaotic: the worst drift is one sample of a spread, which rounding
  // alone moves. Over 8 seeds of the initial velocities: 0.6-1.8e-3 at 0.1 T_R,
  // 0.7-1.8e-4 at 0.05 T_R and 0.4-2.2e-5 at 0.025 T_R, the step at which 1e-4 holds for
  // every seed. This seed gives 5.3e-4, 1.6e-4 and 2.0e-5 with the portable kernel and
  // 5.4e-4, 2.0e-4 and 2.2e-5 with the AVX-512 kernel (its roots by Newton's method): the
  // rounding of a kernel moves the sample, not the order.
  long collisions = 0, collisions_mid = 0, collisions_coarse = 0;
  const double fine = energy_drift(0.025, collisions);
  const double mid = energy_drift(0.05, collisions_mid);
  const double coarse = energy_drift(0.1, collisions_coarse);
  std::printf("energy drift over 1e5 steps: %.3e at 0.1 T_R, %.3e at 0.05 T_R, %.3e at 0.025 T_R (%ld steps in contact)\n",
              coarse, mid, fine, collisions);
  EXPECT_GT(collisions, 10000);  // steps with a contact: the spheres really collided all along
  EXPECT_LT(fine, 1e-4) << "drift over 1e5 steps at 0.025 T_R";
  EXPECT_GT(mid / fine, 2.5) << "error should fall ~8x when dt halves: " << mid << " -> " << fine;
  EXPECT_GT(coarse / mid, 2.5) << "error should fall ~8x when dt halves: " << coarse << " -> " << mid;
}

TEST(DemContact, MovingWallDrivesASphereToTwoSeventhsOfItsSpeed) {
  // A sphere at rest on a belt moving at U: friction accelerates and spins it until it
  // rolls on the belt, at v = 2/7 U (momentum and angular momentum about the contact).
  const double U = 0.2;
  Engine eng = resting_sphere(0.4, 0.0, RollingModel::none, Vec3::Zero(), Vec3::Zero(), Vec3(U, 0, 0));
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  for (double t = 0; t < 0.1; t += dt) eng.step(dt);
  EXPECT_NEAR(eng.particles().v[0], 2.0 / 7.0 * U, 0.01 * U);
}

TEST(DemContact, RotatingCylinderWallPicksUpItsSurfaceVelocity) {
  // A sphere held against the inside of a turning vessel wall (radial "gravity"): it is
  // dragged along the wall and ends rolling at 2/7 of the wall speed omega Rc, up to the
  // curvature correction of order R / Rc = 1 %.
  EngineSettings s = settings(0.5, 0.4, 0.0, RollingModel::none);
  const double rc = 100 * kR, omega = 2.0, U = omega * rc;
  s.gravity = Vec3(9.81, 0, 0);  // pushes the sphere onto the wall at +x
  Engine eng(s);
  Wall w;
  w.kind = Wall::Kind::cylinder;
  w.point = Vec3::Zero();
  w.radius = rc;
  w.omega = omega;
  eng.add_wall(w);
  eng.add(Vec3(rc - kR, 0, 0), kR, 0, 0);
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  for (double t = 0; t < 0.02; t += dt) eng.step(dt);
  const auto& p = eng.particles();
  const double tangential = (-p.x[1] * p.v[0] + p.x[0] * p.v[1]) / std::hypot(p.x[0], p.x[1]);
  EXPECT_GT(tangential, 0.0);  // dragged in the wall's sense of rotation
  EXPECT_NEAR(tangential, 2.0 / 7.0 * U, 0.03 * U);
}

TEST(DemWalls, EllipticalHeadDistanceAndNormal) {
  // Head of radius 0.095 m and depth E = 0.19/6 joining the cylinder at z = 0.1.
  Wall h;
  h.kind = Wall::Kind::elliptical_head;
  h.point = Vec3(0, 0, 0.1);
  h.radius = 0.095;
  h.head_height = 0.19 / 6;
  WallContact c;
  // on the axis: the lowest point of the head is E below the join
  ASSERT_TRUE(wall_contact(h, Vec3(0, 0, 0.1 - h.head_height + 0.001), 0.01, c));
  EXPECT_NEAR(c.gap, 0.001, 1e-12);
  EXPECT_NEAR(c.normal[2], 1.0, 1e-12);
  // near the rim, just below the join: the surface is vertical there
  ASSERT_TRUE(wall_contact(h, Vec3(0.094, 0, 0.0999999), 0.01, c));
  EXPECT_NEAR(c.gap, 0.001, 1e-5);
  EXPECT_NEAR(c.normal[0], -1.0, 1e-3);
  // any inside point: gap is the distance to the nearest of many surface samples
  for (const Vec3& x : {Vec3(0.05, 0.02, 0.08), Vec3(-0.03, 0.06, 0.09), Vec3(0.08, 0.0, 0.085)}) {
    ASSERT_TRUE(wall_contact(h, x, 1.0, c));
    double best = 1e9;
    const double r = std::hypot(x[0], x[1]);
    for (int k = 0; k <= 200000; ++k) {
      const double th = 0.5 * M_PI * k / 200000.0;
      best = std::min(best, std::hypot(h.radius * std::sin(th) - r, (0.1 - h.head_height * std::cos(th)) - x[2]));
    }
    EXPECT_NEAR(c.gap, best, 1e-7) << x.transpose();
    // the surface point x - gap * n lies on the ellipsoid
    const Vec3 q = x - c.gap * c.normal;
    const double qr = std::hypot(q[0], q[1]), qw = 0.1 - q[2];
    EXPECT_NEAR(qr * qr / (h.radius * h.radius) + qw * qw / (h.head_height * h.head_height), 1.0, 1e-6);
  }
  // above the join the head does not act
  EXPECT_FALSE(wall_contact(h, Vec3(0.09, 0, 0.12), 0.001, c));
  // just above the join (within a radius) the head does not act either, wherever the
  // point lies: near the rim the cylinder above takes the contact, near the axis the head
  // is a depth E below (clamping such points onto the join plane once pushed a sphere
  // sideways at 18 m/s)
  Wall cyl = h;
  cyl.kind = Wall::Kind::cylinder;
  cyl.z_min = 0.1;
  for (double r : {0.0, 0.0046, 0.03, 0.06, 0.0941}) {
    const Vec3 x(r, 0.0, 0.1 + 0.0009);
    EXPECT_FALSE(wall_contact(h, x, 1.0, c)) << r;
    EXPECT_EQ(wall_contact(cyl, x, 0.001, c), r > 0.094) << r;
  }
}

TEST(DemWalls, SphereRollsDownTheEllipticalHeadWithTheEnergyOfRolling) {
  // Released at rest off-axis on the head's inner surface, a sphere rolls down without
  // slipping (mu = 0.5 against slopes below 27 degrees) and crosses the axis at
  // v = sqrt(10/7 g dh), dh the drop of its centre along the surface offset by R.
  EngineSettings s = settings(0.5, 0.5, 0.0, RollingModel::none);
  s.gravity = Vec3(0, 0, -9.81);
  Engine eng(s);
  Wall h;
  h.kind = Wall::Kind::elliptical_head;
  h.point = Vec3(0, 0, 0.05);
  h.radius = 0.03;
  h.head_height = 0.01;
  eng.add_wall(h);
  // start: the centre one radius inside the surface point at r = 0.015
  const double qr = 0.015, qw = h.head_height * std::sqrt(1 - qr * qr / (h.radius * h.radius));
  Vec3 n(-qr / (h.radius * h.radius), 0, qw / (h.head_height * h.head_height));  // inward (w down)
  n.normalize();
  const Vec3 start = Vec3(qr, 0, 0.05 - qw) + kR * n;
  eng.add(start, kR, 0, 0);
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  // centre height at the bottom: the surface's lowest point plus R
  const double dh = start[2] - (0.05 - h.head_height + kR);
  double vmax = 0.0;
  for (double t = 0; t < 0.4 && eng.particles().x[0] > -0.005; t += dt) {
    eng.step(dt);
    vmax = std::max(vmax, std::hypot(eng.particles().v[0], eng.particles().v[2]));
  }
  EXPECT_NEAR(vmax, std::sqrt(10.0 / 7.0 * 9.81 * dh), 0.02 * std::sqrt(10.0 / 7.0 * 9.81 * dh));
}

namespace {
// A box of side L periodic along the axes `on`.
PeriodicBox periodic_box(double L, std::array<bool, 3> on) {
  PeriodicBox b;
  b.on = on;
  b.length = {L, L, L};
  return b;
}
}  // namespace

TEST(DemPeriodic, TwoSpheresCollideThroughAPeriodicSide) {
  // one sphere near each x side of a 1 cm period, approaching through the side: they
  // rebound with the input restitution and keep the momentum, both still in the box
  for (double e : {0.2, 0.5, 0.9}) {
    EngineSettings s = settings(e, 0.3, 0.0);
    s.periodic = periodic_box(0.01, {true, false, false});
    Engine eng(s);
    eng.add(Vec3(0.0099 - kR, 0.005, 0.005), kR, 0, 0, Vec3(0.5, 0, 0));
    eng.add(Vec3(0.0001 + kR, 0.005, 0.005), kR, 1, 0, Vec3(-0.5, 0, 0));
    const double dt = Engine::default_rayleigh_fraction(e) * eng.rayleigh_time();
    eng.prepare(dt);
    bool touched = false;
    for (int n = 0; n < 20000; ++n) {
      eng.step(dt);
      touched = touched || eng.stats().contacts > 0;
      if (touched && eng.stats().contacts == 0) break;
    }
    ASSERT_TRUE(touched) << "e = " << e;
    const auto& p = eng.particles();
    const std::size_t a = p.id[0] == 0 ? 0 : 1, b = 1 - a;
    EXPECT_NEAR(p.v[3 * b] - p.v[3 * a], e * 1.0, 0.02 * e) << "e = " << e;
    EXPECT_NEAR(p.v[0] + p.v[3], 0.0, 1e-12);
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_GE(p.x[3 * i], 0.0);
      EXPECT_LT(p.x[3 * i], 0.01);
    }
  }
}

TEST(DemPeriodic, ElasticGasInAFullyPeriodicBoxKeepsItsEnergyAndMomentum) {
  // 300 spheres, e = 1, no friction, no walls: the total momentum is kept to round-off
  // and the energy to the integrator's drift; contacts found by the list equal those of
  // a brute-force search over nearest images.
  EngineSettings s = settings(1.0, 0.0, 0.0, RollingModel::none);
  const double L = 0.03;
  s.periodic = periodic_box(L, {true, true, true});
  Engine eng(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> x;
  while (x.size() < 300) {
    const Vec3 c(L * u(rng), L * u(rng), L * u(rng));
    bool free = true;
    for (const auto& q : x) {
      Vec3 r = c - q;
      s.periodic.nearest_image(r.data());
      free = free && r.norm() > 2.05 * kR;
    }
    if (free) x.push_back(c);
  }
  Vec3 mean = Vec3::Zero();
  std::vector<Vec3> v;
  for (std::size_t i = 0; i < x.size(); ++i) v.emplace_back(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5), mean += v.back();
  mean /= static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], kR, static_cast<double>(i), 0, v[i] - mean);
  const double dt = 0.05 * eng.rayleigh_time();
  eng.prepare(dt);
  const double e0 = eng.kinetic_energy() + eng.contact_energy();
  long contacts = 0;
  for (int n = 0; n < 20000; ++n) {
    eng.step(dt);
    contacts += eng.stats().contacts;
  }
  const auto& p = eng.particles();
  Vec3 mom = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) mom += Vec3(p.v[3 * i], p.v[3 * i + 1], p.v[3 * i + 2]);
  EXPECT_LT(mom.norm(), 1e-12);
  EXPECT_GT(contacts, 1000);
  EXPECT_LT(std::abs(eng.kinetic_energy() + eng.contact_energy() - e0) / e0, 1e-4);
  long brute = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      double r[3] = {p.x[3 * i] - p.x[3 * j], p.x[3 * i + 1] - p.x[3 * j + 1], p.x[3 * i + 2] - p.x[3 * j + 2]};
      s.periodic.nearest_image(r);
      brute += std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]) < 2.0 * kR ? 1 : 0;
    }
  EXPECT_EQ(eng.stats().contacts, brute);
  for (double c : p.x) {
    EXPECT_GE(c, 0.0);
    EXPECT_LT(c, L);
  }
}

TEST(DemTypes, EachPairOfTypesHasItsOwnMaterialAndRestitution) {
  // glass-like A and steel-like B: each pair rebounds with its own restitution, the
  // contact lasts the Hertz time of the mixed effective parameters, and momentum is kept
  EngineSettings s = settings(0.5, 0.0, 0.0, RollingModel::none);
  s.types = {{2500.0, 1e7, 0.25}, {7800.0, 2e8, 0.3}};
  s.pair_interactions = {{0.9, 0.0, 0.0}, {0.5, 0.0, 0.0}, {0.5, 0.0, 0.0}, {0.7, 0.0, 0.0}};
  s.wall_interactions = {{0.8, 0.0, 0.0}, {0.6, 0.0, 0.0}};
  const double e_pair[2][2] = {{0.9, 0.5}, {0.5, 0.7}}, e_wall[2] = {0.8, 0.6};
  for (int a = 0; a < 2; ++a) {
    // onto the floor
    {
      Engine eng(s);
      eng.add_wall(floor_wall());
      eng.add(Vec3(0, 0, kR * 1.0001), kR, 0, 0, Vec3(0, 0, -1.0), a);
      const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
      eng.prepare(dt);
      bool touched = false;
      for (int n = 0; n < 100000; ++n) {
        eng.step(dt);
        touched = touched || eng.stats().wall_contacts > 0;
        if (touched && eng.stats().wall_contacts == 0) break;
      }
      EXPECT_NEAR(vz(eng, 0), e_wall[a], 0.02 * e_wall[a]) << "type " << a << " on the wall";
    }
    for (int b = a; b < 2; ++b) {
      Engine eng(s);
      eng.add(Vec3(-kR * 1.0001, 0, 0), kR, 0, 0, Vec3(0.5, 0, 0), a);
      eng.add(Vec3(kR * 1.0001, 0, 0), kR, 1, 0, Vec3(-0.5, 0, 0), b);
      const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
      eng.prepare(dt);
      const auto& p = eng.particles();
      const double p0 = p.mass[0] * p.v[0] + p.mass[1] * p.v[3];
      bool touched = false;
      int steps = 0;
      for (int n = 0; n < 100000; ++n) {
        eng.step(dt);
        if (eng.stats().contacts > 0) touched = true, ++steps;
        if (touched && eng.stats().contacts == 0) break;
      }
      const std::size_t i = p.id[0] == 0 ? 0 : 1, j = 1 - i;
      EXPECT_NEAR(p.v[3 * j] - p.v[3 * i], e_pair[a][b], 0.02 * e_pair[a][b]) << "types " << a << ", " << b;
      EXPECT_NEAR(p.mass[0] * p.v[0] + p.mass[1] * p.v[3], p0, 1e-12 * std::abs(p.mass[0] + p.mass[1]));
      // masses from each type's density
      EXPECT_NEAR(p.mass[i], s.types[static_cast<std::size_t>(a)].density * 4.0 / 3.0 * M_PI * kR * kR * kR, 1e-15);
      if (e_pair[a][b] > 0.85) {
        // nearly elastic: the duration is the Hertz time of E*, m*, R* of the mixed pair
        const double m_eff = p.mass[0] * p.mass[1] / (p.mass[0] + p.mass[1]);
        const double tc = hertz_contact_duration(m_eff, 0.5 * kR, eng.pair_constants(a, b).e_eff, 1.0);
        EXPECT_NEAR(steps * dt, tc, 0.03 * tc);
      }
    }
  }
  EXPECT_NEAR(effective_youngs(s.types[0], s.types[1]),
              1.0 / ((1 - 0.25 * 0.25) / 1e7 + (1 - 0.3 * 0.3) / 2e8), 1e-6);
}

namespace {
// Two sets of contact constants for the batch tests: a soft one, and one with the second
// set's E* and G* (another material), other friction and rolling, no rolling dashpot.
std::array<PairConstants, 2> two_constant_sets(RollingModel model, double e_second, double g_second) {
  std::array<PairConstants, 2> constants;
  for (int t = 0; t < 2; ++t) {
    PairConstants& c = constants[static_cast<std::size_t>(t)];
    c.e_eff = t ? e_second : 4e6, c.g_eff = t ? g_second : 1.7e6, c.gamma = t ? 0.3 : 0.68;
    c.friction = t ? 0.25 : 0.4, c.rolling = t ? 0.1 : 0.05;
    c.rolling_model = model;
    c.rolling_damping = t ? 0.0 : 0.3;
    c = c.with_derived();
  }
  return constants;
}
// hertz_mindlin() on one contact of a batch test: its result, whether it slides (the
// Coulomb branch), and the Hertz spring's force, the scale of the rounding where the
// spring and the dashpot cancel. h: the springs before, overwritten with those after.
struct ScalarReference {
  ContactResult result;
  bool sliding;
  double spring;
};
ScalarReference scalar_reference(const PairConstants& c, const ContactGeometry& g, std::array<double, 6>& h, double dt) {
  const ContactResult s = hertz_mindlin(c, g, h.data(), dt, 1.0 / dt);
  const Vec3 ft = s.force - s.force.dot(g.n) * g.n;
  const double fn = s.force.dot(g.n);
  return {s, fn > 0.0 && std::abs(ft.norm() - c.friction * fn) < 1e-9 * s.force.norm(),
          4.0 / 3.0 * c.e_eff * std::sqrt(g.r_eff) * std::pow(g.overlap, 1.5)};
}
// A batch's springs (tangential, and rolling with EPSD) against hertz_mindlin()'s for
// contact q, to rounding of the springs before and after.
void expect_springs_agree(int q, bool epsd, const Vec3& xi, const Vec3& mi, const std::array<double, 6>& after,
                          const std::array<double, 6>& before) {
  const Vec3 xs(after[0], after[1], after[2]), ms(after[3], after[4], after[5]);
  const Vec3 xi_before(before[0], before[1], before[2]), m_before(before[3], before[4], before[5]);
  EXPECT_LE((xi - xs).norm(), 1e-12 * (xs.norm() + xi_before.norm()) + 1e-30) << "contact " << q;
  if (epsd) {
    EXPECT_LE((mi - ms).norm(), 1e-12 * (ms.norm() + m_before.norm()) + 1e-30) << "contact " << q;
  }
}
}  // namespace

namespace {
// One batch of random sphere-sphere contacts, sticking and sliding, through the batched
// kernel and through hertz_mindlin() one by one: the force, i's torque and the springs'
// history must agree to rounding. Contact q joins spheres 2q and 2q + 1 and reads list
// entry q; with two pair types every other contact has the second set of constants (the
// kernel gathers them), with one they all have the first (held in registers).
// Explicit: the kernel in AVX-512 vectors (one type), its roots and reciprocals from
// Newton's method.
// uniform: every sphere of radius kR (the masses from it), as a monodisperse bed; the
// kernel told so (SphereState::uniform_radius) takes R*, m* and I* as halves.
template <RollingModel Model, bool OneType, bool Explicit = false>
void compare_batch_with_scalar(std::uint64_t seed, int count, bool masses_from_radii = false, bool uniform = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const auto constants = two_constant_sets(Model, 9e6, 3.1e6);
  constexpr int n = PairBatch::kSize;
  std::vector<double> v(6 * n), w(6 * n), dv_end(6 * n), dw_end(6 * n), mass(2 * n), inertia(2 * n);
  PairBatch b;
  std::vector<ContactGeometry> geometry;
  std::vector<std::array<double, 6>> history;
  const double dt = 2e-6;
  int sliding = 0;
  const auto vec = [](const std::vector<double>& a, std::size_t s) { return Vec3(a[3 * s], a[3 * s + 1], a[3 * s + 2]); };
  const auto set = [](std::vector<double>& a, std::size_t s, const Vec3& x) {
    for (int e = 0; e < 3; ++e) a[3 * s + static_cast<std::size_t>(e)] = x[e];
  };
  for (int q = 0; q < n; ++q) {
    const std::size_t si = 2 * static_cast<std::size_t>(q), sj = si + 1;
    const double ri = uniform ? kR : kR * (0.8 + 0.4 * pos(rng)), rj = uniform ? kR : kR * (0.8 + 0.4 * pos(rng));
    Vec3 dir(u(rng), u(rng), u(rng));
    dir.normalize();
    const double d = (ri + rj) * (1.0 - 0.01 * pos(rng));
    const Vec3 r = d * dir;
    mass[si] = 2500 * 4.19 * ri * ri * ri, mass[sj] = 2500 * 4.19 * rj * rj * rj;
    inertia[si] = 0.4 * mass[si] * ri * ri, inertia[sj] = 0.4 * mass[sj] * rj * rj;
    // every other contact nearly at rest relative to its partner (sticking), the others sliding
    const double sv = q % 2 ? 0.02 : 1e-5, sw = q % 2 ? 100.0 : 0.01;
    for (std::size_t s : {si, sj}) {
      set(v, s, sv * Vec3(u(rng), u(rng), u(rng)));
      set(dv_end, s, 0.5 * sv * Vec3(u(rng), u(rng), u(rng)));
      set(w, s, sw * Vec3(u(rng), u(rng), u(rng)));
      set(dw_end, s, 0.01 * sw * Vec3(u(rng), u(rng), u(rng)));
    }
    // tangential spring from none to beyond the Coulomb limit, not quite in the plane
    const double scale = (q % 4) * (q % 2 ? 2e-6 : 1e-8);
    std::array<double, 6> h{scale * u(rng), scale * u(rng), scale * u(rng), 1e-7 * u(rng), 1e-7 * u(rng), 1e-7 * u(rng)};
    b.hx[q] = h[0], b.hy[q] = h[1], b.hz[q] = h[2], b.mrx[q] = h[3], b.mry[q] = h[4], b.mrz[q] = h[5];
    b.rx[q] = r[0], b.ry[q] = r[1], b.rz[q] = r[2], b.ri[q] = ri, b.rj[q] = rj;
    b.slot_i[q] = si, b.slot_j[q] = sj, b.entry[q] = static_cast<std::size_t>(q);
    b.pair[q] = OneType ? 0 : static_cast<std::size_t>(q % 3 == 1);
    ContactGeometry g;
    g.n = r / d;
    g.overlap = ri + rj - d;
    g.r_eff = ri * rj / (ri + rj), g.m_eff = mass[si] * mass[sj] / (mass[si] + mass[sj]);
    g.i_eff = inertia[si] * inertia[sj] / (inertia[si] + inertia[sj]);
    const Vec3 wi = vec(w, si), wj = vec(w, sj), ei = wi + vec(dw_end, si), ej = wj + vec(dw_end, sj);
    g.v_rel = vec(v, si) - vec(v, sj) + wi.cross(-ri * g.n) - wj.cross(rj * g.n);
    g.v_end = vec(v, si) + vec(dv_end, si) - vec(v, sj) - vec(dv_end, sj) + ei.cross(-ri * g.n) - ej.cross(rj * g.n);
    g.w_rel = wi - wj;
    geometry.push_back(g);
    history.push_back(h);
  }
  // the engine's motion records (contact_batch.hpp, motion::), from the arrays above
  std::vector<double> records(motion::kStride * 2 * n, -1.0);  // the padding must not matter
  for (std::size_t sl = 0; sl < 2 * static_cast<std::size_t>(n); ++sl) {
    double* m = &records[motion::kStride * sl];
    for (std::size_t c = 0; c < 3; ++c)
      m[motion::kRecordDvEnd + c] = dv_end[3 * sl + c], m[motion::kRecordDwEnd + c] = dw_end[3 * sl + c];
    m[motion::kRecordMass] = mass[sl], m[motion::kRecordInertia] = inertia[sl];
    if (masses_from_radii) m[motion::kRecordMass] = m[motion::kRecordInertia] = std::nan("");  // must not be read
  }
  // fewer contacts than the batch holds, and not a multiple of the vector width: the
  // kernel pads the lanes up to one
  b.count = count;
  SphereState state;
  state.v = v.data(), state.w = w.data(), state.motion = records.data();
  state.constants = constants.data();
  if (masses_from_radii || uniform) state.mass_per_cubed_radius = 2500 * 4.19;  // the masses above: ((c R) R) R
  if (uniform) state.uniform_radius = kR;
  static_assert(OneType || !Explicit);
  const double overlap_ratio = Explicit ? hertz_mindlin_batch_avx512(b, state, dt, 1.0 / dt, Model)
                                        : hertz_mindlin_batch<Model, OneType>(b, state, dt, 1.0 / dt);
  double largest = 0.0, force2_max = 0.0;
  for (int q = 0; q < count; ++q) {
    const PairConstants& c = constants[b.pair[q]];
    const std::array<double, 6>& before = history[static_cast<std::size_t>(q)];
    std::array<double, 6> h = before;
    const ContactGeometry& g = geometry[static_cast<std::size_t>(q)];
    const auto [s, slides, spring] = scalar_reference(c, g, h, dt);
    sliding += slides;
    const double ri = b.ri[q], rj = b.rj[q];
    largest = std::max(largest, g.overlap / (2.0 * std::min(ri, rj)));
    const Vec3 f(b.fx[q], b.fy[q], b.fz[q]);
    const Vec3 ti(b.tix[q], b.tiy[q], b.tiz[q]), tj(b.tjx[q], b.tjy[q], b.tjz[q]);
    const Vec3 ts = s.torque_rolling - ri * s.n_cross_ft;
    const Vec3 ts_j = -s.torque_rolling - rj * s.n_cross_ft;  // on the partner
    force2_max = std::max(force2_max, f.squaredNorm());
    // rounding relative to the terms that may cancel: the Hertz spring against its dashpot
    EXPECT_LE((f - s.force).norm(), 1e-12 * (s.force.norm() + spring)) << "contact " << q;
    EXPECT_LE((ti - ts).norm(), 1e-11 * (ts.norm() + kR * (s.force.norm() + spring))) << "contact " << q;
    EXPECT_LE((tj - ts_j).norm(), 1e-11 * (ts_j.norm() + kR * (s.force.norm() + spring))) << "contact " << q;
    expect_springs_agree(q, Model == RollingModel::epsd, Vec3(b.hx[q], b.hy[q], b.hz[q]), Vec3(b.mrx[q], b.mry[q], b.mrz[q]),
                         h, before);
  }
  EXPECT_GT(sliding, 4) << "some contacts must slide (the Coulomb branch)";
  EXPECT_LT(sliding, count - 4) << "and some must stick";
  // (the overlap is a difference of lengths about the diameter: rounding of a few 1e-16
  // of the diameter, not of the overlap)
  EXPECT_NEAR(overlap_ratio, largest, 1e-15) << "the largest overlap over the smaller diameter";
  // the largest |F|^2 (Engine::run's bound of the accelerations), to the rounding of the sum
  EXPECT_NEAR(b.force2_max, force2_max, 1e-14 * force2_max);
  EXPECT_GT(force2_max, 0.0);
}
}  // namespace

namespace {
// The same for sphere-wall contacts: random walls (normal, surface velocity) against
// spheres in every state, through the wall batch and through hertz_mindlin() with the
// wall's geometry (R* = R, m* = m, I* = I, the surface velocity as the partner's). With
// several types every other contact has the second set of constants.
template <RollingModel Model, bool OneType>
void compare_wall_batch_with_scalar(std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  const auto constants = two_constant_sets(Model, 5e10, 2e10);
  constexpr int n = WallBatch::kSize;
  std::vector<double> v(3 * n), w(3 * n), records(motion::kStride * n);
  WallBatch b;
  std::vector<ContactGeometry> geometry;
  std::vector<std::array<double, 6>> history;
  const double dt = 2e-6;
  int sliding = 0;
  for (int q = 0; q < n; ++q) {
    const auto s = static_cast<std::size_t>(q);
    const double r = kR * (0.8 + 0.4 * pos(rng));
    Vec3 nrm(u(rng), u(rng), u(rng));
    nrm.normalize();
    const double mass = 2500 * 4.19 * r * r * r, inertia = 0.4 * mass * r * r;
    const double sv = q % 2 ? 0.02 : 1e-5, sw = q % 2 ? 100.0 : 0.01;
    const Vec3 vs = sv * Vec3(u(rng), u(rng), u(rng)), ws = sw * Vec3(u(rng), u(rng), u(rng));
    const Vec3 dv = 0.5 * sv * Vec3(u(rng), u(rng), u(rng)), dw = 0.01 * sw * Vec3(u(rng), u(rng), u(rng));
    const Vec3 uw = q % 3 ? Vec3(Vec3::Zero()) : Vec3(sv * Vec3(u(rng), u(rng), u(rng)));  // a moving wall
    for (int e = 0; e < 3; ++e) v[3 * s + static_cast<std::size_t>(e)] = vs[e], w[3 * s + static_cast<std::size_t>(e)] = ws[e];
    double* m = &records[motion::kStride * s];
    for (int e = 0; e < 3; ++e) m[motion::kRecordDvEnd + static_cast<std::size_t>(e)] = dv[e], m[motion::kRecordDwEnd + static_cast<std::size_t>(e)] = dw[e];
    m[motion::kRecordMass] = mass, m[motion::kRecordInertia] = inertia;
    const double scale = (q % 4) * (q % 2 ? 2e-6 : 1e-8);
    std::array<double, 6> h{scale * u(rng), scale * u(rng), scale * u(rng), 1e-7 * u(rng), 1e-7 * u(rng), 1e-7 * u(rng)};
    const double overlap = 0.01 * r * pos(rng);
    b.nx[q] = nrm[0], b.ny[q] = nrm[1], b.nz[q] = nrm[2], b.overlap[q] = overlap, b.radius[q] = r;
    b.ux[q] = uw[0], b.uy[q] = uw[1], b.uz[q] = uw[2], b.slot[q] = s, b.type[q] = OneType ? 0 : static_cast<std::size_t>(q % 3 == 1);
    b.hx[q] = h[0], b.hy[q] = h[1], b.hz[q] = h[2], b.mrx[q] = h[3], b.mry[q] = h[4], b.mrz[q] = h[5];
    ContactGeometry g;
    g.n = nrm, g.overlap = overlap, g.r_eff = r, g.m_eff = mass, g.i_eff = inertia;
    g.v_rel = vs + ws.cross(-r * nrm) - uw;
    g.v_end = vs + dv + (ws + dw).cross(-r * nrm) - uw;
    g.w_rel = ws;
    geometry.push_back(g);
    history.push_back(h);
  }
  b.count = count;
  SphereState state;
  state.v = v.data(), state.w = w.data(), state.motion = records.data();
  hertz_mindlin_wall_batch<Model, OneType>(b, state, constants.data(), dt, 1.0 / dt);
  double force2_max = 0.0;
  for (int q = 0; q < count; ++q) {
    const PairConstants& c = constants[b.type[q]];
    const std::array<double, 6>& before = history[static_cast<std::size_t>(q)];
    std::array<double, 6> h = before;
    const ContactGeometry& g = geometry[static_cast<std::size_t>(q)];
    const auto [s, slides, spring] = scalar_reference(c, g, h, dt);
    sliding += slides;
    const Vec3 f(b.fx[q], b.fy[q], b.fz[q]), t(b.tx[q], b.ty[q], b.tz[q]), roll(b.rollx[q], b.rolly[q], b.rollz[q]);
    const Vec3 ts = s.torque_rolling - g.r_eff * s.n_cross_ft;
    force2_max = std::max(force2_max, f.squaredNorm());
    EXPECT_LE((f - s.force).norm(), 1e-12 * (s.force.norm() + spring)) << "contact " << q;
    EXPECT_LE((t - ts).norm(), 1e-11 * (ts.norm() + kR * (s.force.norm() + spring))) << "contact " << q;
    EXPECT_LE((roll - s.torque_rolling).norm(), 1e-11 * (s.torque_rolling.norm() + kR * (s.force.norm() + spring))) << "contact " << q;
    expect_springs_agree(q, Model == RollingModel::epsd, Vec3(b.hx[q], b.hy[q], b.hz[q]), Vec3(b.mrx[q], b.mry[q], b.mrz[q]),
                         h, before);
  }
  EXPECT_GT(sliding, 4) << "some contacts must slide (the Coulomb branch)";
  EXPECT_LT(sliding, count - 4) << "and some must stick";
  // the largest |F|^2 (Engine::run's bound of the accelerations; the padding copies lane
  // 0), to the rounding of the sum
  EXPECT_NEAR(b.force2_max, force2_max, 1e-14 * force2_max);
  EXPECT_GT(force2_max, 0.0);
}
}  // namespace

TEST(DemContact, TheBatchedWallKernelAgreesWithTheScalarOne) {
  for (int count : {WallBatch::kSize, WallBatch::kSize - 5})
    for (std::uint64_t seed : {4, 5, 6}) {
      compare_wall_batch_with_scalar<RollingModel::none, true>(seed, count);
      compare_wall_batch_with_scalar<RollingModel::cdt, true>(seed, count);
      compare_wall_batch_with_scalar<RollingModel::epsd, true>(seed, count);
      compare_wall_batch_with_scalar<RollingModel::none, false>(seed, count);
      compare_wall_batch_with_scalar<RollingModel::cdt, false>(seed, count);
      compare_wall_batch_with_scalar<RollingModel::epsd, false>(seed, count);
    }
}

TEST(DemContact, TheBatchedKernelAgreesWithTheScalarOne) {
  // a full batch, and one whose last vector is partly padding
  for (int count : {PairBatch::kSize, PairBatch::kSize - 3})
    for (std::uint64_t seed : {1, 2, 3}) {
      compare_batch_with_scalar<RollingModel::none, true>(seed, count);
      compare_batch_with_scalar<RollingModel::cdt, true>(seed, count);
      compare_batch_with_scalar<RollingModel::epsd, true>(seed, count);
      compare_batch_with_scalar<RollingModel::none, false>(seed, count);
      compare_batch_with_scalar<RollingModel::cdt, false>(seed, count);
      compare_batch_with_scalar<RollingModel::epsd, false>(seed, count);
    }
}

TEST(DemContact, TheAvx512KernelAgreesWithTheScalarOne) {
  if (!avx512_contact_kernel_built || !has_avx512()) GTEST_SKIP() << "no AVX-512 here";
  // (and with the masses and inertias computed from the radii: the records' then poisoned)
  // (and with one radius for all, as the kernel's monodisperse path)
  for (int radii : {0, 1, 2})
    for (int count : {PairBatch::kSize, PairBatch::kSize - 3})
      for (std::uint64_t seed : {1, 2, 3, 4, 5, 6}) {
        const bool from_radii = radii > 0, uniform = radii == 2;
        compare_batch_with_scalar<RollingModel::none, true, true>(seed, count, from_radii, uniform);
        compare_batch_with_scalar<RollingModel::cdt, true, true>(seed, count, from_radii, uniform);
        compare_batch_with_scalar<RollingModel::epsd, true, true>(seed, count, from_radii, uniform);
      }
}

TEST(DemContact, ABatchCarriesItsUnevaluatedContactsOverInOrder) {
  // The force loop adds a whole row's piece, evaluates the first kSize contacts and keeps
  // the rest: every input of those must move to the front, in order (a field left behind
  // would give a carried contact another contact's geometry, springs or constants).
  // (11 left: moved one by one; 5: moved as a whole vector of 8)
  for (const int left : {11, 5}) {
    PairBatch b{};
    const int total = PairBatch::kSize + left;
    const auto value = [](int q, int field) { return 1000.0 * q + field; };
    for (int q = 0; q < total; ++q) {
      double* fields[] = {&b.rx[q], &b.ry[q], &b.rz[q], &b.ri[q], &b.rj[q], &b.hx[q], &b.hy[q], &b.hz[q], &b.mrx[q], &b.mry[q], &b.mrz[q]};
      for (int f = 0; f < 11; ++f) *fields[f] = value(q, f);
      b.slot_i[q] = static_cast<std::size_t>(value(q, 11)), b.slot_j[q] = static_cast<std::size_t>(value(q, 12));
      b.entry[q] = static_cast<std::size_t>(value(q, 13)), b.pair[q] = static_cast<std::size_t>(value(q, 14));
    }
    b.count = total;
    b.carry_over(PairBatch::kSize, total);
    ASSERT_EQ(b.count, left);
    for (int q = 0; q < b.count; ++q) {
      const int from = PairBatch::kSize + q;
      const double fields[] = {b.rx[q], b.ry[q], b.rz[q], b.ri[q], b.rj[q], b.hx[q], b.hy[q], b.hz[q], b.mrx[q], b.mry[q], b.mrz[q]};
      for (int f = 0; f < 11; ++f) EXPECT_EQ(fields[f], value(from, f)) << "lane " << q << ", field " << f;
      EXPECT_EQ(b.slot_i[q], static_cast<std::size_t>(value(from, 11)));
      EXPECT_EQ(b.slot_j[q], static_cast<std::size_t>(value(from, 12)));
      EXPECT_EQ(b.entry[q], static_cast<std::size_t>(value(from, 13)));
      EXPECT_EQ(b.pair[q], static_cast<std::size_t>(value(from, 14)));
    }
  }
}

namespace {
// A pour of 1500 spheres into a box (or a box periodic in x and y) for 5000 steps: the
// bed forms, so the near lists are made many times, contacts are made and lost, and the
// neighbour list is rebuilt and the spheres reordered. Returns the engine's state.
// read_midway: the contact counts and the state are read every 97 steps, as output and
// checkpoints do (the near lists and the wall rows then write their springs back).
std::vector<double> pour(bool near_lists, bool periodic, int threads, long* near_builds = nullptr,
                         long* list_builds = nullptr, double* near_share = nullptr, bool read_midway = false,
                         bool drift_in_loop = true, long* drifts_in_loop = nullptr, long run_length = 1,
                         long* fused_kicks = nullptr) {
  EngineSettings s = settings(0.5, 0.5, 0.05);
  s.gravity = Vec3(0, 0, -9.81);
  s.near_lists = near_lists;
  s.drift_in_force_loop = drift_in_loop;
  s.reorder_every = 3;
  const double L = 0.03;
  if (periodic) s.periodic = periodic_box(L, {true, true, false});
  Engine eng(s);
  for (int a = periodic ? 2 : 0; a < 3; ++a) {
    Wall lo, hi;
    lo.point = Vec3::Zero(), lo.normal = Vec3::Unit(a);
    hi.point = Vec3(L, L, 0.06), hi.normal = -Vec3::Unit(a);
    eng.add_wall(lo);
    if (a < 2) eng.add_wall(hi);
  }
  RandomFillSpec fill;
  fill.radius = kR;
  fill.lower = Vec3::Constant(1.05 * kR);
  fill.upper = Vec3(L - 1.05 * kR, L - 1.05 * kR, 0.03);
  fill.count = 1500;
  fill.seed = 7;
  const auto x = random_fill_positions(fill);
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], kR, static_cast<double>(i), 0, Vec3(0, 0, -0.5));
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const double dt = 0.1 * eng.rayleigh_time();
  eng.prepare(dt);
  double near_pairs = 0, listed_pairs = 0;
  // (run_length > 1: runs of that many steps, Engine::run, and nothing read between)
  for (long n = 0; n < 5000; n += run_length) {
    if (run_length > 1) eng.run(std::min(run_length, 5000 - n), dt);
    else eng.step(dt);
    if (read_midway && n % 97 == 0) {
      EXPECT_EQ(eng.contact_counts().size(), 1500u);
      EXPECT_FALSE(eng.serialize().empty());
      EXPECT_EQ(eng.particles().size(), 1500u);  // writable: the next first kick runs before the loop
    }
    near_pairs += static_cast<double>(eng.near_pairs()), listed_pairs += static_cast<double>(eng.neighbor_pairs());
  }
  omp_set_num_threads(before);
  if (near_builds) *near_builds = eng.near_list_builds();
  if (list_builds) *list_builds = eng.neighbor_builds();
  if (near_share) *near_share = near_pairs / listed_pairs;
  if (drifts_in_loop) *drifts_in_loop = eng.drifts_in_force_loop();
  if (fused_kicks) *fused_kicks = eng.fused_half_kicks();
  EXPECT_GT(eng.stats().contacts, 1500);  // a bed has formed
  // the per-sphere counts (from the list's flags and the walls' masks) hold each sphere
  // contact twice and each wall contact once
  double counted = 0;
  for (double c : eng.contact_counts()) counted += c;
  EXPECT_EQ(counted, 2.0 * static_cast<double>(eng.stats().contacts) + static_cast<double>(eng.stats().wall_contacts));
  std::printf("%s, %d threads: %ld contacts at the end, %ld near lists, %ld list builds\n", periodic ? "periodic" : "box",
              threads, eng.stats().contacts, eng.near_list_builds(), eng.neighbor_builds());
  return eng.serialize();
}
}  // namespace

TEST(DemNeighbors, TheFirstKickInTheForceLoopGivesTheSameRunBitForBit) {
  // The first half kick done in the force loop, ahead of the rows, is the same
  // operations as before it: the same state to the last bit, on one thread and on two
  // and three (the slots that other threads' rows read moved before the loop), in a box
  // and through periodic sides, with and without near lists, across rebuilds (the steps
  // that rebuild kick before the loop).
  for (const auto& [periodic, threads, near] :
       {std::tuple{false, 1, true}, std::tuple{false, 2, true}, std::tuple{false, 3, true}, std::tuple{true, 2, true},
        std::tuple{false, 2, false}}) {
    long in_loop = 0, off = 0, list_builds = 0;
    const auto fused = pour(near, periodic, threads, nullptr, &list_builds, nullptr, false, true, &in_loop);
    const auto before = pour(near, periodic, threads, nullptr, nullptr, nullptr, false, false, &off);
    const std::string what = std::string(periodic ? "periodic, " : "box, ") + std::to_string(threads) + " threads" +
                             (near ? "" : ", no near lists");
    ASSERT_EQ(fused.size(), before.size()) << what;
    std::size_t differ = 0;
    for (std::size_t k = 0; k < fused.size(); ++k) differ += std::memcmp(&fused[k], &before[k], sizeof(double)) != 0;
    EXPECT_EQ(differ, 0u) << what;
    std::printf("%s: %ld of 5000 first kicks in the force loop, %ld list builds\n", what.c_str(), in_loop, list_builds);
    // most steps in the loop: not the first, those that rebuilt, and those whose bound
    // on the distances from the build reached half the skin (they check it)
    EXPECT_GE(in_loop, 5000 - 2 * list_builds - 1) << what;
    EXPECT_GT(list_builds, 5) << what;
    EXPECT_EQ(off, 0) << what;
  }
}

TEST(DemNeighbors, ARunThatFusesTheHalfKicksGivesTheSameStepsBitForBit) {
  // Engine::run leaves a step's second half kick to the next step's force loop, which
  // does it with its first, where a bound of the accelerations (the largest contact force
  // times the most contacts of a sphere, over the smallest mass, and gravity) keeps that
  // drift within half the skin: the same state to the last bit as step() after step(),
  // on one to three threads, in a box and through periodic sides, with and without near
  // lists, across rebuilds (a run's steps that cannot fuse kick as step() does).
  for (const auto& [periodic, threads, near] :
       {std::tuple{false, 1, true}, std::tuple{false, 2, true}, std::tuple{false, 3, true}, std::tuple{true, 2, true},
        std::tuple{false, 2, false}}) {
    long fused = 0, list_builds = 0;
    const auto run = pour(near, periodic, threads, nullptr, &list_builds, nullptr, false, true, nullptr, 500, &fused);
    const auto steps = pour(near, periodic, threads);
    const std::string what = std::string(periodic ? "periodic, " : "box, ") + std::to_string(threads) + " threads" +
                             (near ? "" : ", no near lists");
    ASSERT_EQ(run.size(), steps.size()) << what;
    std::size_t differ = 0;
    for (std::size_t k = 0; k < run.size(); ++k) differ += std::memcmp(&run[k], &steps[k], sizeof(double)) != 0;
    EXPECT_EQ(differ, 0u) << what;
    std::printf("%s: %ld of 5000 steps did the last one's second half kick, %ld list builds\n", what.c_str(), fused, list_builds);
    // most: not the first of each run, nor those after a rebuild or the bound's limit
    EXPECT_GE(fused, 5000 - 10 - 4 * list_builds) << what;
  }
}

TEST(DemNeighbors, ARunRestartedFromACheckpointKeepsItsBoundAndItsBits) {
  // A restart reads the list from the checkpoint instead of building it: the bound of
  // the fused kicks must count the list's partners there too (K = 0 would let a drift
  // leave half the skin unnoticed), and the run must go on as the uninterrupted one.
  EngineSettings s = settings(0.5, 0.5, 0.05);
  s.gravity = Vec3(0, 0, -9.81);
  Engine a(s), b(s);
  add_open_box(a), add_open_box(b);
  const double dt = pour_into_open_box(a);
  b.deserialize(a.serialize());
  a.run(1, dt), b.run(1, dt);  // (the walls' candidates are found again in the force loop)
  EXPECT_GT(a.contacts_bound(), 6u);
  EXPECT_EQ(b.contacts_bound(), a.contacts_bound());
  a.run(1500, dt), b.run(1500, dt);
  EXPECT_GT(b.fused_half_kicks(), 1400);
  const auto sa = a.serialize(), sb = b.serialize();
  ASSERT_EQ(sa.size(), sb.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < sa.size(); ++k) differ += std::memcmp(&sa[k], &sb[k], sizeof(double)) != 0;
  EXPECT_EQ(differ, 0u);
}

TEST(DemNeighbors, ARestartWithAnotherSkinBuildsItsListAndKeepsEveryContact) {
  // particles.skin changed between the parts of a run: the restarted engine builds its
  // list with its own skin, carrying every contact's springs over, so that its forces are
  // the uninterrupted run's up to the order of the sums.
  EngineSettings s = settings(0.5, 0.5, 0.05);
  s.gravity = Vec3(0, 0, -9.81);
  EngineSettings wide = s;
  wide.skin = 2.0 * kR;  // four times the default quarter diameter
  Engine a(s), b(wide);
  add_open_box(a), add_open_box(b);
  const double dt = pour_into_open_box(a);
  const std::size_t pairs = a.neighbor_pairs();
  b.deserialize(a.serialize());
  EXPECT_GT(b.neighbor_pairs(), 3 * pairs);  // (3 mm around a sphere instead of 2.5)
  for (int n = 0; n < 20; ++n) a.step(dt), b.step(dt);
  EXPECT_GT(a.stats().contacts, 300);
  EXPECT_EQ(b.stats().contacts, a.stats().contacts);
  double worst = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < a.particles().v.size(); ++k) {
    worst = std::max(worst, std::abs(a.particles().v[k] - b.particles().v[k]));
    scale = std::max(scale, std::abs(a.particles().v[k]));
  }
  std::printf("%zu listed pairs, %zu with the wide skin; largest velocity difference %.2e of %.2e m/s\n", pairs,
              b.neighbor_pairs(), worst, scale);
  EXPECT_LT(worst, 1e-9 * scale);  // rounding, not a lost spring
}

TEST(DemNeighbors, ASphereMovedBetweenStepsIsInTheNextForceLoop) {
  // The second half kick forecasts whether the next drift leaves the skin; a sphere
  // moved by hand in between (the writable particles()) must not be missed: the next
  // step kicks before its loop, sees it beyond the skin and rebuilds the list.
  EngineSettings s = settings(0.5, 0.5, 0.05);
  s.gravity = Vec3::Zero();
  Engine eng(s);
  for (int k = 0; k < 700; ++k)  // a row of spheres far apart, at rest
    eng.add(Vec3(0.01 * k, 0.0, 0.0), kR, k, 0);
  const double dt = 0.1 * eng.rayleigh_time();
  eng.prepare(dt);
  for (int n = 0; n < 3; ++n) eng.step(dt);
  EXPECT_EQ(eng.stats().contacts, 0);
  const long builds = eng.neighbor_builds(), in_loop = eng.drifts_in_force_loop();
  EXPECT_GT(in_loop, 0);
  // sphere 5 onto sphere 6, overlapping it by a tenth of a radius
  auto& p = eng.particles();
  p.x[3 * 5] = p.x[3 * 6] - 1.9 * kR;
  eng.step(dt);
  EXPECT_EQ(eng.stats().contacts, 1);
  EXPECT_EQ(eng.neighbor_builds(), builds + 1);
  EXPECT_EQ(eng.drifts_in_force_loop(), in_loop);  // this one kicked before its loop
  eng.step(dt);
  EXPECT_EQ(eng.drifts_in_force_loop(), in_loop + 1);
}

TEST(DemNeighbors, NearListsGiveTheSameRunBitForBit) {
  // The near lists only leave out pairs that cannot touch before they are made anew:
  // the same contacts in the same order, so the same state to the last bit, on one
  // thread and on two, in a box and through periodic sides. Their springs, and the wall
  // rows', kept in the loop's order and written back when the list is read whole, give
  // the same state however often it is read in between.
  for (const auto& [periodic, threads] : {std::pair{false, 1}, std::pair{false, 2}, std::pair{true, 2}}) {
      long near_builds = 0, list_builds = 0;
      double near_share = 0;
      // (the run with them also reads its state midway, which must not change it)
      const auto with = pour(true, periodic, threads, &near_builds, &list_builds, &near_share, true);
      const auto without = pour(false, periodic, threads);
      ASSERT_EQ(with.size(), without.size());
      std::size_t differ = 0;
      for (std::size_t k = 0; k < with.size(); ++k) differ += with[k] != without[k];
      EXPECT_EQ(differ, 0u) << (periodic ? "periodic, " : "box, ") << threads << " threads";
      // made anew many times, across rebuilds, and leaving pairs out
      EXPECT_GT(near_builds, 20);
      EXPECT_GT(list_builds, 5);
      EXPECT_LT(near_share, 0.9);
      EXPECT_GT(near_share, 0.0);
  }
}
