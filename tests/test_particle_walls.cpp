// Particle walls of any shape through signed-distance fields: the field of a box against
// the exact distance, a sphere rebounding from a meshed floor as from the analytic plane,
// a turning paddle that kicks a sphere to (1 + e) times its surface speed while the
// particles' moment on it balances their angular momentum, and the paper's stirred tank,
// whose impeller stirs a bed of particles without letting one into a solid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "dem/dem_engine.hpp"
#include "dem/insertion.hpp"
#include "geometry/particle_walls.hpp"
#include "geometry/voxelize.hpp"

using namespace demvof;
using geometry::Mesh;

namespace {
constexpr double kR = 1e-3;  // sphere radius, m

Mesh box_mesh(const Vec3& lo, const Vec3& hi) {
  Mesh m;
  std::array<Mesh::Vertex_index, 8> v;
  for (int n = 0; n < 8; ++n)
    v[static_cast<std::size_t>(n)] =
        m.add_vertex(geometry::Point((n & 1) ? hi.x() : lo.x(), (n & 2) ? hi.y() : lo.y(), (n & 4) ? hi.z() : lo.z()));
  // corner n: bit 0 = +x, bit 1 = +y, bit 2 = +z; each quad counter-clockwise from outside
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& q : quads) {
    m.add_face(v[q[0]], v[q[1]], v[q[2]]);
    m.add_face(v[q[0]], v[q[2]], v[q[3]]);
  }
  return m;
}

dem::EngineSettings settings(double e, double mu) {
  dem::EngineSettings s;
  s.particle = {2500.0, 1e7, 0.25};
  s.wall = {2500.0, 7e10, 0.3};
  s.particle_particle = {e, mu, 0.0};
  s.particle_wall = {e, mu, 0.0};
  s.rolling_model = dem::RollingModel::none;
  s.gravity = Vec3::Zero();
  return s;
}

dem::Wall field_wall(const Mesh& m, double spacing, double band, double omega = 0.0) {
  dem::Wall w;
  w.kind = dem::Wall::Kind::distance_field;
  w.field = std::make_shared<const dem::DistanceField>(geometry::particle_distance_field(m, spacing, band));
  w.omega = omega;
  w.name = "mesh";
  return w;
}

/// Distance from x to the box [lo, hi] (outside positive), exact.
double box_distance(const Vec3& x, const Vec3& lo, const Vec3& hi) {
  Vec3 out = Vec3::Zero();
  double inside = -1e300;
  for (int d = 0; d < 3; ++d) {
    out[d] = std::max({lo[d] - x[d], x[d] - hi[d], 0.0});
    inside = std::max(inside, std::max(lo[d] - x[d], x[d] - hi[d]));
  }
  return out.norm() > 0.0 ? out.norm() : inside;
}

/// The particle walls of the paper's flat-bottomed baffled tank (Table 1) with its PBT at
/// 400 rpm: floor, vessel, baffles, impeller, shaft; `parts` and `o` as built.
std::vector<dem::Wall> paper_tank_walls(geometry::TankParts& parts, geometry::ParticleWallOptions& o) {
  parts.has_baffles = parts.has_impeller = parts.has_shaft = true;
  parts.interior = geometry::make_vessel_interior(parts.vessel);
  parts.baffle_mesh = geometry::make_baffles(parts.baffles, parts.vessel);
  parts.impeller_mesh = geometry::make_impeller(parts.impeller, parts.vessel);
  parts.shaft_mesh = geometry::make_shaft(parts.impeller, parts.vessel);
  o.spacing = 0.5 * kR;
  o.band = 2.0 * kR;
  o.impeller_omega = 400.0 / 60.0 * 2.0 * std::numbers::pi;
  return geometry::tank_particle_walls(parts, o);
}

// Drop a sphere at 1 m/s onto the floor; the rebound speed over the impact speed.
double restitution_on(const dem::Wall& floor, double e) {
  dem::Engine eng(settings(e, 0.0));
  eng.add_wall(floor);
  eng.add(Vec3(0.0013, -0.0021, kR * 1.0001), kR, 0, 0, Vec3(0, 0, -1.0));
  const double dt = dem::Engine::default_rayleigh_fraction(e) * eng.rayleigh_time();
  eng.prepare(dt);
  for (int s = 0; s < 100000 && !(eng.particles().v[2] > 0 && eng.particles().x[2] > kR * 1.0001); ++s) eng.step(dt);
  return eng.particles().v[2];
}
}  // namespace

TEST(ParticleWalls, DistanceFieldOfABoxIsExactOnItsFacesAndSecondOrderAtItsEdges) {
  const Vec3 lo(-0.01, -0.008, -0.006), hi(0.01, 0.008, 0.006);
  const double h = 5e-4, band = 2e-3;
  const auto f = geometry::particle_distance_field(box_mesh(lo, hi), h, band);
  // stored only near the surface: far less than the dense lattice
  EXPECT_LT(f.stored_blocks(), f.block_count());
  double face_err = 0.0, normal_err = 0.0, edge_err = 0.0, edge_bound = 1e300;
  int faces = 0, edges = 0;
  for (int n = 0; n < 4000; ++n) {
    // quasi-random points in the band around the box
    const Vec3 u(std::fmod(0.618034 * n, 1.0), std::fmod(0.754878 * n, 1.0), std::fmod(0.569840 * n, 1.0));
    const Vec3 x = lo - Vec3::Constant(band) + u.cwiseProduct(hi - lo + Vec3::Constant(2 * band));
    const double exact = box_distance(x, lo, hi);
    if (std::abs(exact) > 0.9 * band) continue;
    double d;
    Vec3 g;
    ASSERT_TRUE(f.sample(x, d, g)) << x.transpose();
    // the nearest point on a face, two lattice cells and more from every edge: the
    // distance is linear there, so trilinear interpolation is exact (float storage)
    int near_edges = 0;
    for (int a = 0; a < 3; ++a) near_edges += (x[a] < lo[a] + 2 * h || x[a] > hi[a] - 2 * h) ? 1 : 0;
    if (near_edges == 1 && exact > 0.0) {
      face_err = std::max(face_err, std::abs(d - exact));
      Vec3 n_exact = Vec3::Zero();
      for (int a = 0; a < 3; ++a) n_exact[a] = x[a] > hi[a] ? 1.0 : (x[a] < lo[a] ? -1.0 : 0.0);
      normal_err = std::max(normal_err, (g.normalized() - n_exact).norm());
      ++faces;
    } else if (exact > 2.0 * h) {
      // beside an edge or a corner, at distance r: the interpolation error of a surface of
      // curvature 1/r is h^2 / (8 r) per axis
      edge_err = std::max(edge_err, std::abs(d - exact) / (3.0 * h * h / (8.0 * exact)));
      edge_bound = 1.0;
      ++edges;
    }
  }
  EXPECT_GT(faces, 300);
  EXPECT_GT(edges, 50);
  EXPECT_LT(face_err, 1e-9);
  EXPECT_LT(normal_err, 1e-6);
  EXPECT_LT(edge_err, edge_bound);
  // inside negative, far away no answer
  double d;
  Vec3 g;
  ASSERT_TRUE(f.sample(Vec3(0, 0, 0.0055), d, g));
  EXPECT_NEAR(d, -5e-4, 1e-9);
  EXPECT_FALSE(f.sample(Vec3(0, 0, 0.006 + 1.5 * band), d, g));
}

TEST(ParticleWalls, SphereReboundsFromAMeshedFloorAsFromThePlane) {
  // the top face of a box at z = 0: the same contact as the analytic plane, to the float
  // storage of the distance
  const dem::Wall mesh = field_wall(box_mesh(Vec3(-0.01, -0.01, -0.004), Vec3(0.01, 0.01, 0.0)), 2.5e-4, 2e-3);
  dem::Wall plane;
  plane.point = Vec3::Zero();
  plane.normal = Vec3::UnitZ();
  for (double e : {0.2, 0.5, 0.9}) {
    const double on_mesh = restitution_on(mesh, e), on_plane = restitution_on(plane, e);
    EXPECT_NEAR(on_mesh, on_plane, 1e-5 * e) << "e = " << e;
    EXPECT_NEAR(on_mesh, e, 0.02 * e) << "e = " << e;
  }
}

TEST(ParticleWalls, TurningPaddleKicksASphereToOnePlusETimesItsSurfaceSpeed) {
  // A 2 mm paddle from r = 5 to 60 mm turns at omega about z and meets a free sphere at
  // rest at r = 40 mm (no gravity, no friction). An immovable wall moving at U along its
  // normal sends the sphere off at (1 + e) U, U = omega x' (x' the contact's distance
  // along the paddle). The particles' moment on the paddle, summed over the contact,
  // balances the sphere's gain of angular momentum about the axis.
  const double omega = 10.0, e = 0.5, r0 = 0.04, half = 1e-3;
  const Mesh paddle = box_mesh(Vec3(0.005, -half, -0.005), Vec3(0.06, half, 0.005));
  const dem::Wall w = field_wall(paddle, 2.5e-4, 2e-3, omega);
  const double phi = 0.1;  // the sphere sits this far ahead of the paddle's mid-plane
  const auto run = [&](dem::Engine& eng, double& impulse_moment, double& t_hit, int steps, double dt) {
    for (int s = 0; s < steps; ++s) {
      eng.step(dt);
      impulse_moment += dt * eng.wall_loads()[0].torque[2];
      if (t_hit < 0 && eng.stats().wall_contacts > 0) t_hit = eng.time();
    }
  };
  dem::Engine eng(settings(e, 0.0));
  eng.add_wall(w);
  eng.add(Vec3(r0 * std::cos(phi), r0 * std::sin(phi), 0.0), kR, 0, 0);
  const double dt = dem::Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  double moment = 0.0, t_hit = -1.0;
  const int steps = static_cast<int>(std::ceil((phi + 0.05) / omega / dt));
  run(eng, moment, t_hit, steps, dt);
  ASSERT_GT(t_hit, 0.0);
  ASSERT_EQ(eng.stats().wall_contacts, 0);  // the kick is over
  const auto& p = eng.particles();
  const Vec3 x(p.x[0], p.x[1], p.x[2]), v(p.v[0], p.v[1], p.v[2]);
  // contact: the sphere's centre at half + R from the mid-plane, at angle ~ phi
  const double x_along = std::sqrt(r0 * r0 - (half + kR) * (half + kR));
  const double U = omega * x_along;
  EXPECT_NEAR(v.norm(), (1.0 + e) * U, 0.01 * (1.0 + e) * U);
  // sent off along the paddle's normal at the angle of contact, anticlockwise
  const double theta = omega * t_hit;
  EXPECT_NEAR(v.normalized().dot(Vec3(-std::sin(theta), std::cos(theta), 0.0)), 1.0, 1e-3);
  const double L = eng.particles().mass[0] * (x[0] * v[1] - x[1] * v[0]);
  EXPECT_GT(L, 0.0);
  EXPECT_NEAR(-moment, L, 0.01 * L);

  // a restart at a step in the contact continues identically (the wall's angle comes
  // from the clock the module sets)
  dem::Engine a(settings(e, 0.0)), b(settings(e, 0.0));
  for (auto* q : {&a, &b}) {
    q->add_wall(w);
    q->add(Vec3(r0 * std::cos(phi), r0 * std::sin(phi), 0.0), kR, 0, 0);
    q->prepare(dt);
  }
  double ma = 0.0, mb = 0.0, ta = -1.0, tb = -1.0;
  const int cut = static_cast<int>((t_hit + 2e-5) / dt);
  run(a, ma, ta, cut, dt);
  b.set_time(0.0);
  run(b, mb, tb, cut, dt);
  dem::Engine c(settings(e, 0.0));
  c.add_wall(w);
  c.deserialize(b.serialize());
  c.set_time(b.time());
  ASSERT_GT(a.stats().wall_contacts, 0);  // cut inside the contact
  run(a, ma, ta, steps - cut, dt);
  run(c, mb, tb, steps - cut, dt);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.particles().x[k], c.particles().x[k]);
    EXPECT_EQ(a.particles().v[k], c.particles().v[k]);
  }
}

TEST(ParticleWalls, PaperTankImpellerStirsTheParticlesAndNoneEntersASolid) {
  // The paper's flat-bottomed baffled tank (Table 1) with its PBT at 400 rpm, dry:
  // spheres of Table 3 fill a layer above the impeller and fall through it for 0.25 s.
  geometry::TankParts parts;
  geometry::ParticleWallOptions o;
  const auto walls = paper_tank_walls(parts, o);
  ASSERT_EQ(walls.size(), 5u);  // floor, vessel, baffles, impeller, shaft

  dem::EngineSettings s = settings(0.5, 0.5);
  s.particle = {2500.0, 1e6, 0.25};  // Table 3
  s.particle_particle.rolling_friction = s.particle_wall.rolling_friction = 0.01;
  s.rolling_model = dem::RollingModel::cdt;
  s.gravity = Vec3(0, 0, -9.81);
  dem::Engine eng(s);
  for (const auto& w : walls) eng.add_wall(w);
  dem::RandomFillSpec fill;
  fill.lower = Vec3(-0.07, -0.07, 0.08);
  fill.upper = Vec3(0.07, 0.07, 0.1);
  fill.radius = kR;
  fill.count = 3000;
  const auto x = dem::random_fill_positions(fill);
  // keep the spheres clear of every wall (the shaft runs through the layer)
  for (const auto& c : x)
    if (eng.clear_of_walls(c, 1.01 * kR)) eng.add(c, kR, 0, 0);
  ASSERT_GT(eng.particles().size(), 2000u);
  const double dt = dem::Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  double max_overlap = 0.0, torque = 0.0, all_walls = 0.0;
  long wall_contacts = 0;
  const int steps = static_cast<int>(0.25 / dt);
  for (int n = 0; n < steps; ++n) {
    eng.step(dt);
    max_overlap = std::max(max_overlap, eng.stats().max_overlap);
    torque += dt * eng.wall_loads()[3].torque[2];
    for (const auto& l : eng.wall_loads()) all_walls += dt * l.torque[2];
    wall_contacts += eng.stats().wall_contacts;
  }
  const auto& p = eng.particles();
  double L = 0.0;
  long outside = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 c(p.x[3 * i], p.x[3 * i + 1], p.x[3 * i + 2]);
    outside += eng.clear_of_walls(c, 0.0) ? 0 : 1;
    L += p.mass[i] * (c[0] * p.v[3 * i + 1] - c[1] * p.v[3 * i]);
  }
  EXPECT_EQ(outside, 0);          // no centre inside a blade, baffle, the shaft or the vessel
  // no sphere pushed through a wall: the deepest overlap is that of a Hertz impact (of
  // two spheres, the softer pair) at the speed a blade tip gives, (1 + e) omega D / 2
  const double v_kick = 1.5 * o.impeller_omega * 0.5 * parts.impeller.diameter;
  const double e_pp = 1.0 / (2.0 * (1.0 - 0.25 * 0.25) / 1e6), m_pp = 0.5 * p.mass[0], r_pp = 0.5 * kR;
  const double hertz = std::pow(15.0 * m_pp * v_kick * v_kick / (16.0 * e_pp * std::sqrt(r_pp)), 0.4);
  std::printf("tank: %zu spheres, %d steps; max overlap %.4f d (Hertz bound %.4f d); L_z %.3e kg m^2/s; "
              "impeller impulse moment %.3e N m s, all walls %.3e; field memory %.1f MiB (impeller)\n",
              p.size(), steps, max_overlap, hertz / (2.0 * kR), L, torque, all_walls,
              static_cast<double>(walls[3].field->memory_bytes()) / 1048576.0);
  EXPECT_LT(max_overlap, hertz / (2.0 * kR));
  EXPECT_GT(max_overlap, 0.1 * hertz / (2.0 * kR));  // and the blades do hit them
  EXPECT_GT(wall_contacts, 0);
  // the impeller turns anticlockwise: it gives the particles angular momentum in its
  // sense, and they brake it (their moment on the impeller is negative)
  EXPECT_GT(L, 0.0);
  EXPECT_LT(torque, 0.0);
  // every wall's moment is about the axis, gravity has none and contacts between spheres
  // cancel: the walls' summed impulse moment is the particles' angular momentum
  EXPECT_NEAR(-all_walls, L, 0.01 * L);
}

TEST(ParticleWalls, TheRingOfATurningSurfaceBoundsItsDistanceAtEveryAngle) {
  // a box beside the axis: its ring is r in [0.01, hypot(0.03, 0.005)], z in [0.02, 0.04]
  const Vec3 lo(0.01, -0.005, 0.02), hi(0.03, 0.005, 0.04);
  const auto ring = geometry::surface_ring(box_mesh(lo, hi), Vec3::Zero());
  EXPECT_NEAR(ring.r_min, 0.01, 1e-15);
  EXPECT_NEAR(ring.r_max, std::hypot(0.03, 0.005), 1e-15);
  EXPECT_EQ(ring.z_lo, 0.02);
  EXPECT_EQ(ring.z_hi, 0.04);
  // the ring's gap never exceeds the distance to the box turned to any angle, and is
  // that distance where the box's nearest point faces the axis
  unsigned seed = 12345u;
  const auto uniform = [&seed](double a, double b) {
    seed = seed * 1664525u + 1013904223u;
    return a + (b - a) * static_cast<double>(seed >> 8) / 16777216.0;
  };
  double tightest = 1e300;
  for (int n = 0; n < 2000; ++n) {
    const Vec3 x(uniform(-0.05, 0.05), uniform(-0.05, 0.05), uniform(0.0, 0.06));
    const double gap = ring.gap(Vec3::Zero(), x);
    for (int a = 0; a < 64; ++a) {
      const double t = 2.0 * std::numbers::pi * a / 64.0, c = std::cos(t), s = std::sin(t);
      const Vec3 in_box_frame(c * x[0] + s * x[1], -s * x[0] + c * x[1], x[2]);
      const double d = box_distance(in_box_frame, lo, hi);
      if (d <= 0.0) continue;
      EXPECT_LE(gap, d + 1e-15);
      tightest = std::min(tightest, d - gap);
    }
  }
  EXPECT_LT(tightest, 1e-4);
  EXPECT_NEAR(ring.gap(Vec3::Zero(), Vec3(0.0, 0.004, 0.03)), 0.006, 1e-15);  // inside the hole
  EXPECT_NEAR(ring.gap(Vec3::Zero(), Vec3(0.0, 0.02, 0.05)), 0.01, 1e-15);    // above
}

TEST(ParticleWalls, ScreeningTheTurningImpellerByItsRingChangesNoContact) {
  // The paper's baffled tank with its PBT at 400 rpm, dry, spheres about the blades: the
  // same run with every sphere checked against the impeller, the shaft and the baffles
  // every step, and with those screened by their rings at each list build.
  geometry::TankParts parts;
  geometry::ParticleWallOptions o;
  const auto ringed = paper_tank_walls(parts, o);
  auto unscreened = ringed;
  int rings = 0;
  for (auto& w : unscreened)
    if (w.kind == dem::Wall::Kind::distance_field) rings += w.ring.bounded() ? 1 : 0, w.ring = dem::SurfaceRing{};
  ASSERT_EQ(rings, 3);  // baffles, impeller, shaft

  dem::EngineSettings s = settings(0.5, 0.5);
  s.particle = {2500.0, 1e6, 0.25};
  s.particle_particle.rolling_friction = s.particle_wall.rolling_friction = 0.01;
  s.rolling_model = dem::RollingModel::cdt;
  s.gravity = Vec3(0, 0, -9.81);
  dem::RandomFillSpec fill;
  fill.lower = Vec3(-0.09, -0.09, 0.04);
  fill.upper = Vec3(0.09, 0.09, 0.09);
  fill.radius = kR;
  fill.count = 4000;
  const auto x = dem::random_fill_positions(fill);
  const auto make = [&](const std::vector<dem::Wall>& walls) {
    auto eng = std::make_unique<dem::Engine>(s);
    for (const auto& w : walls) eng->add_wall(w);
    for (const auto& c : x)
      if (eng->clear_of_walls(c, 1.01 * kR)) eng->add(c, kR, 0, 0);
    return eng;
  };
  auto a = make(ringed), b = make(unscreened);
  ASSERT_EQ(a->particles().size(), b->particles().size());
  ASSERT_GT(a->particles().size(), 2000u);
  const double dt = dem::Engine::kDefaultRayleighFraction * a->rayleigh_time();
  a->prepare(dt);
  b->prepare(dt);
  long contacts = 0;
  double checked_a = 0.0, checked_b = 0.0;
  for (int n = 0; n < 3000; ++n) {
    a->step(dt);
    b->step(dt);
    contacts += a->stats().wall_contacts;
    checked_a += static_cast<double>(a->wall_candidate_pairs());
    checked_b += static_cast<double>(b->wall_candidate_pairs());
    ASSERT_EQ(a->stats().wall_contacts, b->stats().wall_contacts) << "step " << n;
  }
  for (std::size_t k = 0; k < a->particles().x.size(); ++k) {
    ASSERT_EQ(a->particles().x[k], b->particles().x[k]);
    ASSERT_EQ(a->particles().v[k], b->particles().v[k]);
  }
  for (std::size_t w = 0; w < ringed.size(); ++w) EXPECT_EQ(a->wall_loads()[w].torque[2], b->wall_loads()[w].torque[2]);
  std::printf("wall contacts %ld over 3000 steps; sphere-wall pairs checked a step: %.0f screened, %.0f not\n", contacts,
              checked_a / 3000.0, checked_b / 3000.0);
  EXPECT_GT(contacts, 3000);             // the blades, the shaft and the baffles are touched
  EXPECT_LT(checked_a, 0.5 * checked_b);  // and most spheres are far from them
}

TEST(ParticleWalls, TheHeadsScreeningBoundNeverExceedsItsContactDistance) {
  // The elliptical head of the paper's vessel (T = 0.19 m, E = T/4): head_gap_bound, which
  // screens the head at each list build, stays below the distance the force loop finds
  // (wall_contact) everywhere below the join, and is within a few millimetres of it on
  // the axis; above the join, where the head never acts, it grows with the height.
  dem::Wall head;
  head.kind = dem::Wall::Kind::elliptical_head;
  head.radius = 0.095, head.head_height = 0.0475;
  head.point = Vec3(0.0, 0.0, 0.0475);
  unsigned seed = 7u;
  const auto uniform = [&seed](double a, double b) {
    seed = seed * 1664525u + 1013904223u;
    return a + (b - a) * static_cast<double>(seed >> 8) / 16777216.0;
  };
  int below = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vec3 x(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.01, 0.06));
    dem::WallContact c;
    const double bound = dem::head_gap_bound(head, x, kR);
    if (!dem::wall_contact(head, x, 1e300, c)) {
      EXPECT_GE(x[2], head.point[2]);  // no contact only above the join
      EXPECT_NEAR(bound, kR + x[2] - head.point[2], 1e-15);
      continue;
    }
    ++below;
    EXPECT_LE(bound, c.gap + 1e-12) << x.transpose();
  }
  EXPECT_GT(below, 5000);
  dem::WallContact c;
  const Vec3 on_axis(0.0, 0.0, 0.01);  // 10 mm above the lowest point
  ASSERT_TRUE(dem::wall_contact(head, on_axis, 1e300, c));
  EXPECT_NEAR(c.gap, 0.01, 1e-9);
  EXPECT_NEAR(dem::head_gap_bound(head, on_axis, kR), 0.01, 1e-6);
}
