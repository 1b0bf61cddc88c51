// Measures the DEM contact model against its analytic references and prints Markdown
// tables for docs/validation.md (scripts/validation/dem_contact.py splices them in).
// The unit tests (tests/test_dem_contact.cpp) assert the same quantities.
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <initializer_list>
#include <string>
#include <vector>

#include "dem/insertion.hpp"

#include "dem/dem_engine.hpp"

using namespace demvof;
using namespace demvof::dem;

namespace {
constexpr double kR = 1e-3;

EngineSettings settings(double e, double mu, double mu_r, RollingModel rm) {
  EngineSettings s;
  s.particle = {2500.0, 1e7, 0.25};
  s.wall = {2500.0, 7e10, 0.3};
  s.particle_particle = {e, mu, mu_r};
  s.particle_wall = {e, mu, mu_r};
  s.rolling_model = rm;
  s.gravity = Vec3::Zero();
  return s;
}

// Sphere onto the floor at 1 m/s from `gap` above it (the phase at which the contact
// starts within a step): rebound ratio and steps in contact.
void wall_impact(double e, double frac, double& measured, long& steps, double gap = 1e-7) {
  Engine eng(settings(e, 0.0, 0.0, RollingModel::none));
  eng.add_wall(Wall{});
  eng.add(Vec3(0, 0, kR + gap), kR, 0, 0, Vec3(0, 0, -1.0));
  const double dt = frac * eng.rayleigh_time();
  eng.prepare(dt);
  steps = 0;
  for (int k = 0; k < 1000000 && !(eng.particles().v[2] > 0 && eng.particles().x[2] > kR * 1.0001); ++k) {
    eng.step(dt);
    steps += eng.particles().x[2] < kR;
  }
  measured = eng.particles().v[2];
}

Engine on_floor(double mu, double mu_r, RollingModel rm, const Vec3& v0, const Vec3& w0) {
  EngineSettings s = settings(0.5, mu, mu_r, rm);
  s.gravity = Vec3(0, 0, -9.81);
  Engine eng(s);
  eng.add_wall(Wall{});
  const double m = s.particle.density * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double ov = std::pow(m * 9.81 / (4.0 / 3.0 * effective_youngs(s.particle, s.wall) * std::sqrt(kR)), 2.0 / 3.0);
  eng.add(Vec3(0, 0, kR - ov), kR, 0, 0, v0);
  for (int d = 0; d < 3; ++d) eng.particles().w[d] = w0[d];
  return eng;
}
}  // namespace

// Poured bed: `n` spheres (d = 2 mm, rho = 2500, E = 1e7, e = 0.5, mu = 0.5, mu_r) filled at
// random into a 40 x 40 mm column, settled under gravity until at rest. Returns the solid
// fraction in an interior window (3 d from the side walls and the floor, 3 d below the
// bed's top) and the mean contacts per particle.
void poured_bed(long n, double mu_r, double& phi, double& contacts, double& top) {
  EngineSettings s = settings(0.5, 0.5, mu_r, RollingModel::cdt);
  s.gravity = Vec3(0, 0, -9.81);
  Engine eng(s);
  const double L = 0.04, H = 0.4, d = 2 * kR;
  add_box_walls(eng, Vec3::Zero(), Vec3(L, L, H));
  RandomFillSpec fill;
  fill.radius = kR;
  fill.lower = Vec3::Constant(kR);
  fill.count = n;
  // fill at a solid fraction of 0.2 (fast to place, short fall)
  const double height = static_cast<double>(n) * M_PI / 6 * d * d * d / (0.2 * L * L);
  fill.upper = Vec3(L - kR, L - kR, std::min(H - kR, height));
  const auto x = random_fill_positions(fill);
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], kR, static_cast<double>(i), 0);
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  // settle: past the fall time, until the rms speed is below 5 mm/s (the LIGGGHTS peer's
  // criterion)
  double t = 0.0;
  while (t < 3.0) {
    for (int k = 0; k < 2000; ++k, t += dt) eng.step(dt);
    if (t > std::sqrt(2 * height / 9.81) + 0.05 && eng.rms_speed() < 0.005) break;
  }
  const auto& p = eng.particles();
  top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x[3 * i + 2] + kR);
  const double lo = 3 * d, hi = L - 3 * d, zlo = 3 * d, zhi = top - 3 * d;
  // volume of spheres inside the window, by sub-sampling each sphere near the window edge
  double vol = 0.0;
  const int ns = 12;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 c(p.x[3 * i], p.x[3 * i + 1], p.x[3 * i + 2]);
    long in = 0, all = 0;
    for (int a = 0; a < ns; ++a)
      for (int b = 0; b < ns; ++b)
        for (int q = 0; q < ns; ++q) {
          const Vec3 y = c + kR * Vec3(2.0 * (a + 0.5) / ns - 1, 2.0 * (b + 0.5) / ns - 1, 2.0 * (q + 0.5) / ns - 1);
          if ((y - c).squaredNorm() > kR * kR) continue;
          ++all;
          in += y[0] > lo && y[0] < hi && y[1] > lo && y[1] < hi && y[2] > zlo && y[2] < zhi;
        }
    vol += M_PI / 6 * d * d * d * static_cast<double>(in) / static_cast<double>(all);
  }
  phi = vol / ((hi - lo) * (hi - lo) * (zhi - zlo));
  contacts = 2.0 * static_cast<double>(eng.stats().contacts) / static_cast<double>(p.size());
}

// Column collapse in a slot: `n` spheres fill a 25 mm wide column against the left wall
// of a 120 mm x 12 mm slot and collapse into a heap. Returns the angle of repose (degrees)
// fitted to the heap's surface between 20 % and 80 % of its height.
double repose_angle(long n, double mu_r, double& height) {
  EngineSettings s = settings(0.5, 0.5, mu_r, RollingModel::cdt);
  s.gravity = Vec3(0, 0, -9.81);
  Engine eng(s);
  const double d = 2 * kR, Lx = 0.12, Ly = 0.012, H = 0.4;
  add_box_walls(eng, Vec3::Zero(), Vec3(Lx, Ly, H));
  RandomFillSpec fill;
  fill.radius = kR;
  fill.lower = Vec3::Constant(kR);
  const double col = 0.025;
  const double top = static_cast<double>(n) * M_PI / 6 * d * d * d / (0.35 * col * Ly);
  fill.upper = Vec3(col - kR, Ly - kR, std::min(H - kR, top));
  fill.count = n;
  const auto x = random_fill_positions(fill);
  for (std::size_t i = 0; i < x.size(); ++i) eng.add(x[i], kR, static_cast<double>(i), 0);
  const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
  eng.prepare(dt);
  double t = 0.0;
  while (t < 4.0) {
    for (int k = 0; k < 2000; ++k, t += dt) eng.step(dt);
    if (t > std::sqrt(2 * top / 9.81) + 0.2 && eng.rms_speed() < 0.002) break;
  }
  // surface profile: highest sphere top per 2 d wide bin along x
  const auto& p = eng.particles();
  const int bins = static_cast<int>(Lx / d);
  std::vector<double> h(static_cast<std::size_t>(bins), 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int b = std::min(bins - 1, static_cast<int>(p.x[3 * i] / d));
    h[static_cast<std::size_t>(b)] = std::max(h[static_cast<std::size_t>(b)], p.x[3 * i + 2] + kR);
  }
  height = *std::max_element(h.begin(), h.end());
  // least-squares slope of the bins between 20 % and 80 % of the heap height
  double sx = 0, sz = 0, sxx = 0, sxz = 0;
  int m = 0;
  for (int b = 0; b < bins; ++b) {
    const double z = h[static_cast<std::size_t>(b)];
    if (z < 0.2 * height || z > 0.8 * height) continue;
    const double xc = (b + 0.5) * d;
    sx += xc, sz += z, sxx += xc * xc, sxz += xc * z, ++m;
  }
  const double slope = (m * sxz - sx * sz) / (m * sxx - sx * sx);
  return std::atan(-slope) * 180.0 / M_PI;
}

int main(int argc, char** argv) {
  if (argc > 2 && std::string(argv[1]) == "--repose") {
    const long n = std::atol(argv[2]);
    std::printf("Column of %ld spheres (d = 2 mm, e = 0.5, mu = 0.5, CDT) collapsing in a 120 x 12 mm slot; angle of "
                "repose fitted to the heap surface between 20 %% and 80 %% of its height:\n\n"
                "| mu_r | heap height | angle of repose |\n|---|---|---|\n",
                n);
    for (double mu_r : {0.0, 0.1, 0.3}) {
      double height;
      const double angle = repose_angle(n, mu_r, height);
      std::printf("| %.2f | %.1f mm | %.1f deg |\n", mu_r, 1000 * height, angle);
      std::fflush(stdout);
    }
    return 0;
  }
  if (argc > 2 && std::string(argv[1]) == "--bed") {
    // `--bed N`: the poured-bed table only
    const long n = std::atol(argv[2]);
    std::printf("Poured bed of %ld spheres (d = 2 mm, e = 0.5, mu = 0.5, CDT) in a 40 x 40 mm column, settled; "
                "solid fraction in the interior window (3 d from walls, floor and top):\n\n"
                "| mu_r | bed height | solid fraction | contacts per particle |\n|---|---|---|---|\n",
                n);
    for (double mu_r : {0.0, 0.1}) {
      double phi, c, top;
      poured_bed(n, mu_r, phi, c, top);
      std::printf("| %.2f | %.1f mm | %.4f | %.2f |\n", mu_r, 1000 * top, phi, c);
      std::fflush(stdout);
    }
    return 0;
  }
  std::printf("Sphere (d = 2 mm, E = 1e7 Pa, nu = 0.25, rho = 2500) onto a wall (E = 7e10 Pa, nu = 0.3) "
              "at 1 m/s, no friction. Rebound speed / impact speed against the input restitution, by time step "
              "(fraction of the Rayleigh time; the default is %.2f, %.2f below e = %.1f). The error is the range "
              "over 40 phases at which the contact starts within a step (starting gaps spread over one step of "
              "travel):\n\n",
              Engine::kDefaultRayleighFraction, Engine::kLowRestitutionFraction, Engine::kLowRestitution);
  std::printf("| e input | dt / T_R | steps in contact | error range over phases |\n|---|---|---|---|\n");
  for (double e : {0.2, 0.5, 0.9})
    for (double f : {0.05, 0.1, 0.2, 0.4}) {
      double m, lo = 1e300, hi = -1e300;
      long steps;
      wall_impact(e, f, m, steps);
      const double dt = f * rayleigh_time(kR, settings(e, 0.0, 0.0, RollingModel::none).particle);
      for (int k = 0; k < 40; ++k) {
        long st;
        wall_impact(e, f, m, st, 1e-9 + dt * 1.0 * k / 40.0);
        lo = std::min(lo, (m - e) / e);
        hi = std::max(hi, (m - e) / e);
      }
      std::printf("| %.1f | %.2f | %ld | %+.2f to %+.2f %% |\n", e, f, steps, 100.0 * lo, 100.0 * hi);
    }

  std::printf("\nAnalytic references at the default step:\n\n| test | model | analytic | measured | error |\n|---|---|---|---|---|\n");
  {
    Engine eng(settings(1.0, 0.0, 0.0, RollingModel::none));
    eng.add_wall(Wall{});
    const double v0 = 0.8;
    eng.add(Vec3(0, 0, kR), kR, 0, 0, Vec3(0, 0, -v0));
    const double dt = 0.02 * eng.rayleigh_time();
    eng.prepare(dt);
    long in = 0;
    for (int s = 0; s < 1000000; ++s) {
      eng.step(dt);
      if (eng.particles().x[2] < kR) ++in;
      else if (in > 0) break;
    }
    const double tc = hertz_contact_duration(eng.particles().mass[0], kR, eng.wall_constants().e_eff, v0);
    std::printf("| Hertz contact duration, 0.8 m/s (dt 0.02 T_R) | elastic Hertz | %.4e s | %.4e s | %+.2f %% |\n", tc,
                static_cast<double>(in) * dt, 100.0 * (static_cast<double>(in) * dt - tc) / tc);
  }
  {
    const double v0 = 0.3, mu = 0.3;
    Engine eng = on_floor(mu, 0.0, RollingModel::none, Vec3(v0, 0, 0), Vec3::Zero());
    const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
    eng.prepare(dt);
    for (double t = 0; t < 4.0 * v0 / (7.0 * mu * 9.81); t += dt) eng.step(dt);
    const double v = eng.particles().v[0];
    std::printf("| sliding sphere, v0 = 0.3 m/s, mu = 0.3 | Coulomb, no rolling resistance | 5/7 v0 = %.5f m/s | %.5f m/s | %+.2f %% |\n",
                5.0 / 7.0 * v0, v, 100.0 * (v - 5.0 / 7.0 * v0) / (5.0 / 7.0 * v0));
  }
  for (auto rm : {RollingModel::cdt, RollingModel::epsd}) {
    const double v0 = 0.2, mu_r = 0.05;
    Engine eng = on_floor(0.5, mu_r, rm, Vec3(v0, 0, 0), Vec3(0, v0 / kR, 0));
    const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
    eng.prepare(dt);
    const double a = 5.0 / 7.0 * mu_r * 9.81, s = v0 * v0 / (2 * a);
    for (double t = 0; t < 1.3 * v0 / a; t += dt) eng.step(dt);
    const double x = eng.particles().x[0];
    std::printf("| rolling sphere, v0 = 0.2 m/s, mu_r = 0.05 | %s rolling resistance | stops at %.4f m | %.4f m | %+.2f %% |\n",
                rm == RollingModel::cdt ? "CDT" : "EPSD", s, x, 100.0 * (x - s) / s);
  }
  {
    const double U = 0.2;
    EngineSettings s = settings(0.5, 0.4, 0.0, RollingModel::none);
    s.gravity = Vec3(0, 0, -9.81);
    Engine eng(s);
    Wall w;
    w.velocity = Vec3(U, 0, 0);
    eng.add_wall(w);
    const double m = s.particle.density * 4.0 / 3.0 * M_PI * kR * kR * kR;
    const double ov = std::pow(m * 9.81 / (4.0 / 3.0 * effective_youngs(s.particle, s.wall) * std::sqrt(kR)), 2.0 / 3.0);
    eng.add(Vec3(0, 0, kR - ov), kR, 0, 0);
    const double dt = Engine::kDefaultRayleighFraction * eng.rayleigh_time();
    eng.prepare(dt);
    for (double t = 0; t < 0.1; t += dt) eng.step(dt);
    const double v = eng.particles().v[0];
    std::printf("| sphere at rest on a belt moving at 0.2 m/s | moving wall, mu = 0.4 | 2/7 U = %.5f m/s | %.5f m/s | %+.2f %% |\n",
                2.0 / 7.0 * U, v, 100.0 * (v - 2.0 / 7.0 * U) / (2.0 / 7.0 * U));
  }
  return 0;
}
