// Particle-to-grid kernels (paper eqs 16-17) and grid-to-particle interpolation: volume
// and force conserved exactly for every model, the dual-grid kernel's shape, fallback and
// boundary handling, its smoothness against the central model, the divided model's
// lattice error, and trilinear interpolation exact for linear fields.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "coupling/interpolation.hpp"
#include "coupling/porosity_kernel.hpp"
#include "grid/grid.hpp"

using namespace demvof;
using namespace demvof::coupling;

namespace {

constexpr BoundaryKind W = BoundaryKind::wall;
constexpr BoundaryKind P = BoundaryKind::periodic;
/// A registered kernel by name.
const PorosityKernel* kernel(std::string_view name) { return &find_porosity_kernel(name); }
/// Every registered kernel.
const std::span<const PorosityKernel* const> kModels = porosity_kernels();
std::string to_string(const PorosityKernel* m) { return std::string(m->name); }

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// (i, j, k) of a padded flat index.
Index3 decode(const Grid& g, long c) {
  const long px = g.stride(1) / g.stride(0), py = g.stride(2) / g.stride(1);
  return {static_cast<int>(c % px) - g.ghost(), static_cast<int>((c / px) % py) - g.ghost(),
          static_cast<int>(c / (px * py)) - g.ghost()};
}

bool interior(const Grid& g, long c) {
  const Index3 ijk = decode(g, c);
  for (int d = 0; d < 3; ++d)
    if (ijk[d] < 0 || ijk[d] >= g.n(d)) return false;
  return true;
}

struct Particles {
  std::vector<double> x, r;
  std::size_t size() const { return r.size(); }
  void add(const Vec3& p, double radius) {
    x.insert(x.end(), {p[0], p[1], p[2]});
    r.push_back(radius);
  }
};

// Random particles anywhere: across the periodic boundaries (also a period outside),
// and on wall axes right up to, and slightly beyond, the walls.
Particles random_particles(const Grid& g, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles ps;
  const Vec3 L = g.extent();
  for (std::size_t p = 0; p < n; ++p) {
    const double r = g.h() * (0.1 + 1.4 * u(rng));
    Vec3 x;
    for (int d = 0; d < 3; ++d) {
      const double lo = g.boundary(d) == P ? -0.5 * L[d] : -0.5 * r;
      const double hi = g.boundary(d) == P ? 1.5 * L[d] : L[d] + 0.5 * r;
      x[d] = g.origin()[d] + lo + (hi - lo) * u(rng);
    }
    ps.add(x, r);
  }
  return ps;
}

// Non-overlapping spheres of one radius inside the walls, at about `fraction` solid.
Particles dilute_packing(const Grid& g, double radius, double fraction, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 L = g.extent();
  const auto target = static_cast<std::size_t>(fraction * L.prod() / sphere_volume(radius));
  std::vector<Vec3> placed;
  while (placed.size() < target) {
    Vec3 x;
    for (int d = 0; d < 3; ++d) x[d] = g.origin()[d] + radius + (L[d] - 2 * radius) * u(rng);
    bool free = true;
    for (const Vec3& y : placed) free = free && (x - y).squaredNorm() >= 4 * radius * radius;
    if (free) placed.push_back(x);
  }
  Particles ps;
  for (const Vec3& x : placed) ps.add(x, radius);
  return ps;
}

double interior_sum(const Grid& g, const std::vector<double>& f) {
  double s = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) s += f[g.index(i, j, k)];
  return s;
}

std::vector<double> solid_field(const Grid& g, const KernelOptions& o, const Particles& ps, KernelWeights& w) {
  build_weights(g, o, ps.x.data(), ps.r.data(), ps.size(), w);
  auto solid = g.make_field(0.0);
  deposit_volume(g, w, ps.r.data(), ps.size(), solid);
  return solid;
}

// Weights of every particle: interior, receiving cells, non-negative, summing to 1.
void expect_valid_weights(const Grid& g, const KernelWeights& w, std::size_t n, const std::vector<char>* mask) {
  ASSERT_EQ(w.start.size(), n + 1);
  for (std::size_t p = 0; p < n; ++p) {
    double sum = 0.0;
    ASSERT_LT(w.start[p], w.start[p + 1]) << "particle " << p << " has no cell";
    for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) {
      EXPECT_TRUE(interior(g, w.cell[q]));
      if (mask) {
        EXPECT_NE((*mask)[w.cell[q]], 0) << "masked cell received a share";
      }
      EXPECT_GE(w.weight[q], 0.0);
      sum += w.weight[q];
    }
    // Recursive summation of m terms errs by at most (m - 1) u, u = eps / 2.
    const auto m = static_cast<double>(w.start[p + 1] - w.start[p]);
    EXPECT_NEAR(sum, 1.0, m * std::numeric_limits<double>::epsilon()) << "particle " << p;
  }
}

Grid test_grid() { return Grid({12, 10, 8}, 0.01, Vec3(0.1, -0.2, 0.3), {P, W, P}, 2); }

// Solid cells: the layer next to the low y wall and a block in the middle.
std::vector<char> test_mask(const Grid& g) {
  std::vector<char> mask(g.padded_size(), 0);
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 1; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) mask[g.index(i, j, k)] = !(i >= 4 && i < 7 && j >= 3 && j < 6);
  return mask;
}

KernelOptions options(const PorosityKernel* m, const std::vector<char>* mask = nullptr) {
  KernelOptions o;
  o.model = m;
  o.fluid_cells = mask;
  return o;
}

}  // namespace

TEST(PorosityKernel, ParsesModelNames) {
  for (const PorosityKernel* m : kModels) EXPECT_EQ(&find_porosity_kernel(to_string(m)), m);
  try {
    find_porosity_kernel("pcm");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("pcm"), std::string::npos);
    EXPECT_NE(what.find("central, divided, dual_grid"), std::string::npos);
  }
}

TEST(PorosityKernel, ConservesVolumeForEveryModel) {
  const Grid g = test_grid();
  const Particles ps = random_particles(g, 2500, 7);  // above the size where build_weights goes parallel
  const std::vector<char> mask = test_mask(g);
  double expected = 0.0;
  for (double r : ps.r) expected += sphere_volume(r);
  for (const PorosityKernel* m : kModels)
    for (const std::vector<char>* msk : {static_cast<const std::vector<char>*>(nullptr), &mask}) {
      SCOPED_TRACE(to_string(m) + (msk ? " masked" : ""));
      KernelWeights w;
      const auto solid = solid_field(g, options(m, msk), ps, w);
      expect_valid_weights(g, w, ps.size(), msk);
      const double deposited = interior_sum(g, solid) * g.cell_volume();
      EXPECT_NEAR(deposited / expected, 1.0, 1e-13);
      EXPECT_NEAR(std::accumulate(solid.begin(), solid.end(), 0.0) * g.cell_volume() / expected, 1.0, 1e-13)
          << "something landed in a ghost";
    }
}

TEST(PorosityKernel, PorosityStaysInUnitIntervalForDilutePacking) {
  const Grid g({20, 20, 20}, 1.0, Vec3::Zero(), {P, W, W}, 2);
  const Particles ps = dilute_packing(g, 0.4, 0.03, 11);
  for (const PorosityKernel* m : kModels) {
    KernelWeights w;
    const auto solid = solid_field(g, options(m), ps, w);
    double lo = 1.0, hi = 0.0;
    for (int k = 0; k < g.nz(); ++k)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const double eps = 1.0 - solid[g.index(i, j, k)];
          lo = std::min(lo, eps);
          hi = std::max(hi, eps);
        }
    std::printf("[ dilute   ] %-9s eps in [%.4f, %.4f], %zu particles\n", to_string(m).c_str(), lo, hi, ps.size());
    EXPECT_GE(lo, 0.0) << to_string(m);
    EXPECT_LE(hi, 1.0) << to_string(m);
  }
}

TEST(PorosityKernel, DualGridAtCellCentreGivesSevenCells) {
  const Grid g({8, 8, 8}, 0.02, Vec3(-0.1, 0.0, 0.05), {W, W, W}, 2);
  Particles ps;
  ps.add(g.cell_centre(4, 3, 5), 1.01 * g.h() / 4.0);  // a R = 1.01 h: the six face neighbours
  KernelWeights w;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), 1, w);
  ASSERT_EQ(w.start[1], 7u);
  std::vector<long> expected = {g.index(4, 3, 5), g.index(3, 3, 5), g.index(5, 3, 5), g.index(4, 2, 5),
                                g.index(4, 4, 5), g.index(4, 3, 4), g.index(4, 3, 6)};
  std::vector<long> got(w.cell.begin(), w.cell.end());
  std::sort(expected.begin(), expected.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  for (double x : w.weight) EXPECT_NEAR(x, 1.0 / 7.0, 1e-16);
}

TEST(PorosityKernel, SmoothDualGridConservesVolumeAndIsContinuousInThePosition) {
  // 2 mm spheres on 4 mm cells (the paper's tanks), a = 4: moved in steps of 1 um along a
  // path that crosses cell faces and kernel edges, the smooth shares keep sum 1 and move
  // eps by O(step); the equal shares jump by a sizeable share of a sphere at once
  const Grid g({10, 10, 10}, 0.004, Vec3::Zero(), {W, W, W}, 2);
  const double R = 0.001, step = 1e-6;
  auto solid_of = [&](bool smooth, const Vec3& x) {
    KernelOptions o = options(kernel("dual_grid"));
    o.smooth = smooth;
    KernelWeights w;
    build_weights(g, o, x.data(), &R, 1, w);
    double sum = 0.0;
    for (double q : w.weight) sum += q;
    EXPECT_NEAR(sum, 1.0, 1e-14);
    std::vector<double> solid(g.padded_size(), 0.0);
    deposit_volume(g, w, &R, 1, solid);
    return solid;
  };
  double worst_smooth = 0.0, worst_equal = 0.0;
  Vec3 x(0.0181, 0.0172, 0.0163);
  std::vector<double> s0 = solid_of(true, x), e0 = solid_of(false, x);
  for (int k = 0; k < 4000; ++k) {
    x += Vec3(step, 0.7 * step, 0.4 * step);
    const std::vector<double> s1 = solid_of(true, x), e1 = solid_of(false, x);
    for (std::size_t c = 0; c < s1.size(); ++c) {
      worst_smooth = std::max(worst_smooth, std::abs(s1[c] - s0[c]));
      worst_equal = std::max(worst_equal, std::abs(e1[c] - e0[c]));
    }
    s0 = s1, e0 = e1;
  }
  // a sphere is 4.19e-9 m^3 = 0.065 of a cell: the kernel's slope times 1.3 um of path
  // moves a cell's solid fraction by some 1e-5; a cell entering the equal ball, by 1e-3
  EXPECT_LT(worst_smooth, 1e-4);
  EXPECT_GT(worst_equal, 1e-3);
}

TEST(PorosityKernel, GaussianIsContinuousInThePosition) {
  // the same path as the smooth dual grid above: the shifted Gaussian has no jump where a
  // cell centre crosses its support, so eps moves by O(step) only
  const Grid g({10, 10, 10}, 0.004, Vec3::Zero(), {W, W, W}, 2);
  const double R = 0.001, step = 1e-6;
  auto solid_of = [&](const Vec3& x) {
    KernelWeights w;
    build_weights(g, options(kernel("gaussian")), x.data(), &R, 1, w);
    std::vector<double> solid(g.padded_size(), 0.0);
    deposit_volume(g, w, &R, 1, solid);
    return solid;
  };
  double worst = 0.0;
  Vec3 x(0.0181, 0.0172, 0.0163);
  std::vector<double> s0 = solid_of(x);
  for (int k = 0; k < 4000; ++k) {
    x += Vec3(step, 0.7 * step, 0.4 * step);
    const std::vector<double> s1 = solid_of(x);
    for (std::size_t c = 0; c < s1.size(); ++c) worst = std::max(worst, std::abs(s1[c] - s0[c]));
    s0 = s1;
  }
  std::printf("[ gaussian ] largest change of a cell's solid fraction per 1.3 um: %.3e\n", worst);
  EXPECT_LT(worst, 1e-4);
}

// The solid fraction the Gaussian kernel deposits against the continuous filter it samples,
// phi(x) = V_p (exp(-r^2 / (2 sigma^2)) - exp(-9/2)) / I for r < 3 sigma, with
// I = (2 pi sigma^2)^(3/2) (erf(3/sqrt 2) - 3 sqrt(2/pi) exp(-9/2)) - exp(-9/2) 4/3 pi (3 sigma)^3
// its integral. The discrete shares are the filter at the cell centres renormalised by
// their sum, a midpoint rule for I: second order in h / sigma, so the error falls about
// fourfold when the cells are halved.
TEST(PorosityKernel, GaussianSamplesTheContinuousFilterToSecondOrder) {
  const double R = 1.0, a = 4.0, sigma = a * R / 3.0;
  const double edge = std::exp(-4.5);
  const double integral = std::pow(2.0 * std::numbers::pi * sigma * sigma, 1.5) *
                              (std::erf(3.0 / std::sqrt(2.0)) - 3.0 * std::sqrt(2.0 / std::numbers::pi) * edge) -
                          edge * 4.0 / 3.0 * std::numbers::pi * std::pow(3.0 * sigma, 3);
  double previous = 0.0;
  for (double h : {sigma / 2.0, sigma / 4.0, sigma / 8.0}) {
    const int n = static_cast<int>(std::ceil(8.0 * sigma / h));
    const Grid g({n, n, n}, h, Vec3::Zero(), {P, P, P}, 2);
    const Vec3 x = Vec3::Constant(0.5 * n * h) + h * Vec3(0.31, -0.17, 0.08);
    KernelOptions o = options(kernel("gaussian"));
    o.a = a;
    KernelWeights w;
    build_weights(g, o, x.data(), &R, 1, w);
    std::vector<double> solid = g.make_field(0.0);
    deposit_volume(g, w, &R, 1, solid);
    const double peak = sphere_volume(R) * (1.0 - edge) / integral;
    double worst = 0.0;
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const double r2 = (g.cell_centre(i, j, k) - x).squaredNorm();
          const double filter = r2 < 9.0 * sigma * sigma ? std::exp(-r2 / (2.0 * sigma * sigma)) - edge : 0.0;
          const double expected = sphere_volume(R) * filter / integral;
          worst = std::max(worst, std::abs(solid[static_cast<std::size_t>(g.index(i, j, k))] - expected) / peak);
        }
    std::printf("[ gaussian ] sigma / h = %.0f: largest error %.3e of the peak\n", sigma / h, worst);
    if (previous > 0.0) {
      EXPECT_GT(previous / worst, 3.0) << "sigma / h " << sigma / h;
    }
    previous = worst;
  }
  EXPECT_LT(previous, 1e-5);
}

TEST(PorosityKernel, DualGridSmallParticleFallsBackToOwnCell) {
  const Grid g({8, 8, 8}, 1.0, Vec3::Zero(), {W, W, W}, 2);
  Particles ps;
  ps.add(Vec3(4.3, 4.6, 4.45), 0.2 / 4.0);  // nearest centre 0.23 h away, a R = 0.2 h
  KernelWeights w;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), 1, w);
  ASSERT_EQ(w.start[1], 1u);
  EXPECT_EQ(w.cell[0], g.index(4, 4, 4));
  EXPECT_EQ(w.weight[0], 1.0);
  // Its own cell masked: the nearest fluid cell takes it (centre (3.5, 4.5, 4.5) is 0.81 h away).
  std::vector<char> mask(g.padded_size(), 1);
  mask[g.index(4, 4, 4)] = 0;
  build_weights(g, options(kernel("dual_grid"), &mask), ps.x.data(), ps.r.data(), 1, w);
  ASSERT_EQ(w.start[1], 1u);
  EXPECT_EQ(w.cell[0], g.index(3, 4, 4));
}

TEST(PorosityKernel, DualGridWrapsAcrossPeriodicAxis) {
  const Grid g({10, 10, 10}, 1.0, Vec3::Zero(), {P, W, W}, 2);
  Particles ps;
  ps.add(Vec3(0.2, 5.3, 5.1), 0.5);  // a R = 2 h reaches x = -1.8, i.e. cells i = 9, 8
  ps.add(Vec3(5.2, 5.3, 5.1), 0.5);  // the same offset in the middle
  ps.add(Vec3(10.2, 5.3, 5.1), 0.5);  // one period on: the same cells as the first
  KernelWeights w;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), 3, w);
  EXPECT_EQ(w.start[1] - w.start[0], w.start[2] - w.start[1]) << "the kernel lost cells at the boundary";
  EXPECT_EQ(w.start[1] - w.start[0], w.start[3] - w.start[2]);
  double high_side = 0.0;
  for (std::size_t q = w.start[0]; q < w.start[1]; ++q)
    if (decode(g, w.cell[q])[0] >= 8) high_side += w.weight[q];
  EXPECT_GT(high_side, 0.2);
  for (std::size_t q = 0; q < w.start[1]; ++q) EXPECT_EQ(w.cell[q], w.cell[q + w.start[2]]);
}

TEST(PorosityKernel, DualGridDropsCellsBeyondWallAndRenormalises) {
  const Grid g({10, 10, 10}, 1.0, Vec3::Zero(), {P, W, W}, 2);
  Particles ps;
  ps.add(Vec3(5.2, 0.5, 5.1), 0.5);  // touching the low y wall
  ps.add(Vec3(5.2, 5.5, 5.1), 0.5);
  KernelWeights w;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), 2, w);
  const std::size_t near = w.start[1], free = w.start[2] - w.start[1];
  EXPECT_LT(near, free);
  EXPECT_GT(near, free / 2);
  for (std::size_t q = 0; q < near; ++q) EXPECT_NEAR(w.weight[q], 1.0 / static_cast<double>(near), 1e-16);
}

// Brute force over every interior cell, minimum image on periodic axes: the cells and
// weights the dual-grid and divided kernels must produce (kernels narrower than half a
// period, so no cell is reached twice).
TEST(PorosityKernel, MatchesBruteForce) {
  const Grid g({11, 9, 10}, 0.5, Vec3(-1.0, 0.5, 0.0), {P, W, P}, 2);
  Particles ps = random_particles(g, 150, 21);
  for (double& r : ps.r) r *= 0.4;  // a R <= 2.4 h
  for (const PorosityKernel* m : {kernel("dual_grid"), kernel("divided")}) {
    KernelWeights w;
    build_weights(g, options(m), ps.x.data(), ps.r.data(), ps.size(), w);
    for (std::size_t p = 0; p < ps.size(); ++p) {
      const Vec3 x(ps.x[3 * p], ps.x[3 * p + 1], ps.x[3 * p + 2]);
      std::map<long, double> expected;
      if (m == kernel("dual_grid")) {
        const double reach = 4.0 * ps.r[p];
        for (int k = 0; k < g.nz(); ++k)
          for (int j = 0; j < g.ny(); ++j)
            for (int i = 0; i < g.nx(); ++i) {
              Vec3 d = g.cell_centre(i, j, k) - x;
              for (int a = 0; a < 3; ++a)
                if (g.boundary(a) == P) d[a] -= g.extent()[a] * std::round(d[a] / g.extent()[a]);
              if (d.norm() <= reach) expected[g.index(i, j, k)] += 1.0;
            }
      } else {
        const int s = 5;
        const double step = 2 * ps.r[p] / s;
        for (int k = 0; k < s; ++k)
          for (int j = 0; j < s; ++j)
            for (int i = 0; i < s; ++i) {
              const Vec3 q = x + step * Vec3(i + 0.5, j + 0.5, k + 0.5) - Vec3::Constant(ps.r[p]);
              if ((q - x).norm() > ps.r[p]) continue;
              int c[3];
              for (int a = 0; a < 3; ++a) {
                const int n = g.n(a);
                int ci = static_cast<int>(std::floor((q[a] - g.origin()[a]) / g.h()));
                c[a] = g.boundary(a) == P ? ((ci % n) + n) % n : std::clamp(ci, 0, n - 1);
              }
              expected[g.index(c[0], c[1], c[2])] += 1.0;
            }
      }
      if (expected.empty()) continue;  // the fallback, tested on its own
      double total = 0.0;
      for (const auto& [c, v] : expected) total += v;
      ASSERT_EQ(w.start[p + 1] - w.start[p], expected.size()) << to_string(m) << " particle " << p;
      for (std::size_t q = w.start[p]; q < w.start[p + 1]; ++q) {
        ASSERT_EQ(expected.count(w.cell[q]), 1u) << to_string(m) << " particle " << p;
        EXPECT_NEAR(w.weight[q], expected[w.cell[q]] / total, 1e-15);
      }
    }
  }
}

TEST(PorosityKernel, DualGridIsSmootherThanCentral) {
  // One particle (d = h, a R = 2 h) crossing the face x = 5 h in 1000 steps.
  const Grid g({10, 10, 10}, 1.0, Vec3::Zero(), {W, W, W}, 2);
  const double R = 0.5, vp = sphere_volume(R) / g.cell_volume();
  double jump[2] = {0.0, 0.0};
  std::size_t fewest = 1000000;
  for (int model = 0; model < 2; ++model) {
    const KernelOptions o = options(model == 0 ? kernel("central") : kernel("dual_grid"));
    KernelWeights w;
    std::vector<double> previous;
    for (int s = 0; s <= 1000; ++s) {
      Particles ps;
      ps.add(Vec3(4.5 + s / 1000.0, 5.3, 5.1), R);
      const auto solid = solid_field(g, o, ps, w);
      if (model == 1) fewest = std::min(fewest, w.start[1]);
      if (!previous.empty())
        for (std::size_t c = 0; c < solid.size(); ++c)
          jump[model] = std::max(jump[model], std::abs(solid[c] - previous[c]));
      previous = solid;
    }
  }
  const double bound = vp / static_cast<double>(fewest);
  std::printf("[ jumps    ] central %.4f (V_p/V_cell = %.4f), dual_grid %.4f (bound %.4f, >= %zu cells)\n", jump[0], vp,
              jump[1], bound, fewest);
  EXPECT_NEAR(jump[0], vp, 1e-12);
  EXPECT_LE(jump[1], bound * (1.0 + 1e-12));
  EXPECT_GT(jump[1], 0.0);
}

TEST(PorosityKernel, DividedLargeParticleFillsDeepCells) {
  // R = 3 h on a lattice of spacing delta = 2R/s = h/5: every cell holds 5^3 points, so a
  // deep cell gets V_p / (N_in delta^3) of its volume. The kept cubes lie between the
  // spheres of radius R -+ r0, r0 = sqrt(3) delta / 2, which bounds that ratio.
  const Grid g({16, 16, 16}, 1.0, Vec3::Zero(), {W, W, W}, 2);
  const double R = 3.0;
  KernelOptions o = options(kernel("divided"));
  o.divided_points = 30;
  const double delta = 2 * R / o.divided_points, r0 = std::sqrt(3.0) * delta / 2;
  const double lo = std::pow(R / (R + r0), 3), hi = std::pow(R / (R - r0), 3);
  for (const Vec3& centre : {Vec3(8.0, 8.0, 8.0), Vec3(8.37, 7.81, 8.13)}) {
    Particles ps;
    ps.add(centre, R);
    KernelWeights w;
    const auto solid = solid_field(g, o, ps, w);
    EXPECT_NEAR(interior_sum(g, solid) * g.cell_volume() / sphere_volume(R), 1.0, 1e-13);
    int deep = 0;
    double worst = 0.0;
    for (int k = 0; k < 16; ++k)
      for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
          if ((g.cell_centre(i, j, k) - centre).norm() > R - std::sqrt(3.0) / 2) continue;  // not wholly inside
          const double phi = solid[g.index(i, j, k)];
          EXPECT_GE(phi, lo);
          EXPECT_LE(phi, hi);
          worst = std::max(worst, std::abs(phi - 1.0));
          ++deep;
        }
    EXPECT_GT(deep, 20);
    std::printf("[ divided  ] R = 3h, s = 30: %d deep cells, |phi - 1| <= %.4f (bound [%.3f, %.3f])\n", deep, worst,
                lo, hi);
  }
}

TEST(PorosityKernel, DividedSmallParticleStaysInItsCell) {
  const Grid g({6, 6, 6}, 1.0, Vec3::Zero(), {W, W, W}, 2);
  Particles ps;
  ps.add(Vec3(2.5, 3.4, 1.6), 0.3);
  ps.add(Vec3(3.0 + 1e-9, 3.5, 3.5), 0.3);  // just right of a face: 3 of 5 lattice columns to the right
  KernelWeights w;
  build_weights(g, options(kernel("divided")), ps.x.data(), ps.r.data(), 2, w);
  ASSERT_EQ(w.start[1], 1u);
  EXPECT_EQ(w.cell[0], g.index(2, 3, 1));
  EXPECT_EQ(w.weight[0], 1.0);
  ASSERT_EQ(w.start[2] - w.start[1], 2u);
  double right = 0.0;
  for (std::size_t q = 1; q < 3; ++q)
    if (w.cell[q] == g.index(3, 3, 3)) right = w.weight[q];
  // The share on the right: the fraction of the points inside whose column (x offset 0,
  // 0.4 R, 0.8 R) lies right of the face.
  int inside = 0, right_points = 0;
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i)
        if ((2 * i - 4) * (2 * i - 4) + (2 * j - 4) * (2 * j - 4) + (2 * k - 4) * (2 * k - 4) <= 25) {
          ++inside;
          right_points += i >= 2;
        }
  EXPECT_NEAR(right, static_cast<double>(right_points) / inside, 1e-15);
}

TEST(PorosityKernel, CentralClampsOntoWallCells) {
  const Grid g({6, 6, 6}, 1.0, Vec3::Zero(), {P, W, W}, 2);
  Particles ps;
  ps.add(Vec3(-0.25, -0.1, 6.05), 0.3);  // beyond the y and z walls, across the x period
  KernelWeights w;
  build_weights(g, options(kernel("central")), ps.x.data(), ps.r.data(), 1, w);
  ASSERT_EQ(w.start[1], 1u);
  EXPECT_EQ(w.cell[0], g.index(5, 0, 5));
}

TEST(PorosityKernel, DepositVectorConservesForce) {
  const Grid g = test_grid();
  const Particles ps = random_particles(g, 500, 3);
  const std::vector<char> mask = test_mask(g);
  std::mt19937 rng(5);
  std::normal_distribution<double> nd(0.0, 1e-3);
  std::vector<double> f(3 * ps.size());
  for (double& v : f) v = nd(rng);
  for (const PorosityKernel* m : kModels) {
    KernelWeights w;
    build_weights(g, options(m, &mask), ps.x.data(), ps.r.data(), ps.size(), w);
    std::array<std::vector<double>, 3> out{g.make_field(), g.make_field(), g.make_field()};
    deposit_vector(g, w, f.data(), ps.size(), out);
    for (int d = 0; d < 3; ++d) {
      double total = 0.0, scale = 0.0;
      for (std::size_t p = 0; p < ps.size(); ++p) {
        total += f[3 * p + d];
        scale += std::abs(f[3 * p + d]);
      }
      EXPECT_NEAR(interior_sum(g, out[d]) * g.cell_volume(), total, 1e-13 * scale) << to_string(m) << " axis " << d;
    }
  }
}

TEST(PorosityKernel, RebuildReusesStorage) {
  const Grid g = test_grid();
  const Particles ps = random_particles(g, 300, 9);
  KernelWeights w;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), ps.size(), w);
  const long* cells = w.cell.data();
  const double* weights = w.weight.data();
  const std::vector<long> first = w.cell;
  build_weights(g, options(kernel("dual_grid")), ps.x.data(), ps.r.data(), ps.size(), w);
  EXPECT_EQ(w.cell.data(), cells);
  EXPECT_EQ(w.weight.data(), weights);
  EXPECT_EQ(w.cell, first);
}

TEST(PorosityKernel, RejectsBadInput) {
  const Grid g = test_grid();
  Particles ps;
  ps.add(Vec3(0.15, -0.15, 0.35), 0.005);
  KernelWeights w;
  KernelOptions o = options(kernel("dual_grid"));
  o.a = 0.0;
  EXPECT_THROW(build_weights(g, o, ps.x.data(), ps.r.data(), 1, w), std::invalid_argument);
  o = options(kernel("divided"));
  o.divided_points = 0;
  EXPECT_THROW(build_weights(g, o, ps.x.data(), ps.r.data(), 1, w), std::invalid_argument);
  const std::vector<char> short_mask(10, 1);
  EXPECT_THROW(build_weights(g, options(kernel("central"), &short_mask), ps.x.data(), ps.r.data(), 1, w),
               std::invalid_argument);
  ps.x[1] = std::nan("");
  EXPECT_THROW(build_weights(g, options(kernel("central")), ps.x.data(), ps.r.data(), 1, w), std::runtime_error);
}

// Timing at the production size: 50k particles of d = h, a = 4 (run with
// --gtest_also_run_disabled_tests; the numbers are quoted in docs/theory.md). Random
// order, and sorted by cell as the DEM's linked-cell reordering leaves them.
TEST(PorosityKernel, StabilityMapOfAPackedBedAgainstCellSizeOverDiameter) {
  // A bed of spheres at solid fraction 0.5 (a jittered cubic lattice of spacing
  // (pi/3)^(1/3) d), on cells of h/d = 1 ... 5: the porosity of the cells inside the bed
  // should be uniform (0.5). Central puts each sphere in one cell, so at h/d = 1 a cell
  // holds 0, 1 or 2 of them (eps 1, 0.48, -0.05: out of [0, 1]) and the spread only
  // falls to a few per cent by h/d = 3 (the paper's limit); the dual grid (a = 4) spreads
  // each sphere over the cells within 2 d, and stays bounded and smooth at every ratio.
  // Kernel-level map; the flow-level one (which model keeps a coupled run stable) is
  // still to do (docs/validation.md, section 8).
  const double d = 1.0, spacing = std::cbrt(std::numbers::pi / 3.0) * d;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2 * d, 0.2 * d);
  const double L = 30.0 * d;
  std::vector<double> x, r;
  for (double z = 0.5 * spacing; z < L; z += spacing)
    for (double y = 0.5 * spacing; y < L; y += spacing)
      for (double xx = 0.5 * spacing; xx < L; xx += spacing) {
        x.insert(x.end(), {xx + jitter(rng), y + jitter(rng), z + jitter(rng)});
        r.push_back(0.5 * d);
      }
  std::printf("[ map      ] h/d   central: min eps, std   dual grid: min eps, std   (%zu spheres, solid 0.5)\n", r.size());
  for (double ratio : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0}) {
    const double h = ratio * d;
    const int n = static_cast<int>(std::floor(L / h));
    const Grid g({n, n, n}, h, Vec3::Zero(), {P, P, P}, 2);
    double stats[2][2];
    int m = 0;
    for (const PorosityKernel* model : {kernel("central"), kernel("dual_grid")}) {
      KernelWeights w;
      build_weights(g, options(model), x.data(), r.data(), r.size(), w);
      std::vector<double> solid = g.make_field(0.0);
      deposit_volume(g, w, r.data(), r.size(), solid);
      // the cells wholly inside the lattice (the periodic box is a little larger than the
      // lattice when L is not a multiple of h, so stay two cells clear of its end)
      double emin = 1.0, sum = 0.0, sum2 = 0.0;
      long cells = 0;
      for (int k = 2; k < n - 2; ++k)
        for (int j = 2; j < n - 2; ++j)
          for (int i = 2; i < n - 2; ++i) {
            const double e = 1.0 - solid[static_cast<std::size_t>(g.index(i, j, k))];
            emin = std::min(emin, e);
            sum += e;
            sum2 += e * e;
            ++cells;
          }
      const double mean = sum / static_cast<double>(cells);
      stats[m][0] = emin;
      stats[m][1] = std::sqrt(std::max(0.0, sum2 / static_cast<double>(cells) - mean * mean));
      ++m;
    }
    std::printf("[ map      ] %.1f   %+.3f  %.3f              %+.3f  %.3f\n", ratio, stats[0][0], stats[0][1], stats[1][0],
                stats[1][1]);
    EXPECT_GT(stats[1][0], 0.3) << "dual grid, h/d = " << ratio;        // bounded
    EXPECT_LT(stats[1][1], 0.06) << "dual grid, h/d = " << ratio;       // smooth
    // smoother than central where the kernel reaches past its own cell (a R = 2 d >= h/2);
    // from h/d = 4 on it is the central kernel (the fallback), so the same field
    if (ratio <= 2.5) {
      EXPECT_LT(stats[1][1], 0.6 * stats[0][1]) << "h/d = " << ratio;
    } else {
      EXPECT_LE(stats[1][1], stats[0][1] * 1.05) << "h/d = " << ratio;
    }
    if (ratio < 2.0) {
      EXPECT_LT(stats[0][0], 0.0) << "central leaves [0, 1] at h/d = " << ratio;
    }
  }
}

TEST(PorosityKernel, DISABLED_Timing50k) {
  const Grid g({64, 64, 64}, 1.0, Vec3::Zero(), {P, W, W}, 2);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.5, 63.5);
  std::vector<Vec3> centres(50000);
  for (Vec3& c : centres) c = Vec3(u(rng), u(rng), u(rng));
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  auto run = [&](const char* order) {
    Particles ps;
    for (const Vec3& c : centres) ps.add(c, 0.5);
    std::vector<double> f(3 * ps.size(), 1.0);
    for (const PorosityKernel* m : kModels) {
      KernelWeights w;
      auto solid = g.make_field();
      std::array<std::vector<double>, 3> out{g.make_field(), g.make_field(), g.make_field()};
      build_weights(g, options(m), ps.x.data(), ps.r.data(), ps.size(), w);  // warm-up
      double t_build = 1e9, t_vol = 1e9, t_vec = 1e9;                       // best of 10
      for (int r = 0; r < 10; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        build_weights(g, options(m), ps.x.data(), ps.r.data(), ps.size(), w);
        const auto t1 = std::chrono::steady_clock::now();
        deposit_volume(g, w, ps.r.data(), ps.size(), solid);
        const auto t2 = std::chrono::steady_clock::now();
        deposit_vector(g, w, f.data(), ps.size(), out);
        const auto t3 = std::chrono::steady_clock::now();
        t_build = std::min(t_build, ms(t0, t1));
        t_vol = std::min(t_vol, ms(t1, t2));
        t_vec = std::min(t_vec, ms(t2, t3));
      }
      std::printf("[ timing   ] %-6s %-9s %4.1f cells/particle: build %5.2f ms, deposit_volume %4.2f ms, "
                  "deposit_vector %4.2f ms\n",
                  order, to_string(m).c_str(), static_cast<double>(w.cell.size()) / 50000.0, t_build, t_vol, t_vec);
    }
  };
  run("random");
  auto key = [](const Vec3& c) { return std::floor(c[0]) + 64 * (std::floor(c[1]) + 64 * std::floor(c[2])); };
  std::sort(centres.begin(), centres.end(), [&](const Vec3& a, const Vec3& b) { return key(a) < key(b); });
  run("sorted");
}

// ---------------------------------------------------------------------------------------
// Interpolation

namespace {

// Position of padded node (i, j, k) of a grid whose nodes sit at shift (in cells).
Vec3 node(const Grid& g, int i, int j, int k, const Vec3& shift) {
  return g.origin() + g.h() * Vec3(i + shift[0], j + shift[1], k + shift[2]);
}

template <class F>
std::vector<double> sample_everywhere(const Grid& g, const Vec3& shift, F&& f) {
  auto out = g.make_field();
  const int gh = g.ghost();
  for (int k = -gh; k < g.nz() + gh; ++k)
    for (int j = -gh; j < g.ny() + gh; ++j)
      for (int i = -gh; i < g.nx() + gh; ++i) out[g.index(i, j, k)] = f(node(g, i, j, k, shift));
  return out;
}

Vec3 face_shift(int d) {
  Vec3 s(0.5, 0.5, 0.5);
  s[d] = 0.0;
  return s;
}

std::vector<Vec3> random_points(const Grid& g, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> pts;
  for (int p = 0; p < n; ++p) pts.push_back(g.origin() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(g.extent()));
  return pts;
}

}  // namespace

TEST(Interpolation, ExactForLinearVelocity) {
  const Grid g({7, 6, 5}, 0.1, Vec3(0.3, -0.1, 0.2), {W, W, W}, 2);
  Eigen::Matrix3d A;
  A << 0.3, -1.2, 0.7, 2.0, 0.1, -0.4, -0.6, 0.9, 1.5;
  const Vec3 b(0.2, -0.5, 1.1);
  std::vector<double> u[3];
  for (int d = 0; d < 3; ++d) u[d] = sample_everywhere(g, face_shift(d), [&](const Vec3& x) { return (A * x + b)[d]; });
  for (const Vec3& x : random_points(g, 200, 2)) {
    const Vec3 v = interpolate_velocity(g, u[0], u[1], u[2], x);
    EXPECT_LT((v - (A * x + b)).norm(), 1e-12);
  }
}

TEST(Interpolation, ExactForLinearScalarAndItsGradient) {
  const Grid g({7, 6, 5}, 0.1, Vec3(0.3, -0.1, 0.2), {W, P, W}, 2);
  const Vec3 b(1.5, -2.0, 0.25);
  const auto f = sample_everywhere(g, Vec3(0.5, 0.5, 0.5), [&](const Vec3& x) { return 3.0 + b.dot(x); });
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Vec3& x0 : random_points(g, 200, 3)) {
    Vec3 x = x0;
    x[1] = g.origin()[1] + 0.6 * g.h() + u(rng) * (g.extent()[1] - 1.2 * g.h());  // a linear field is not periodic
    EXPECT_NEAR(interpolate_cell(g, f, x), 3.0 + b.dot(x), 1e-12);
    EXPECT_LT((interpolate_gradient(g, f, x) - b).norm(), 1e-12);
  }
}

TEST(Interpolation, CurlOfALinearVelocityIsExact) {
  // u = A x + b has curl (A32 - A23, A13 - A31, A21 - A12) everywhere
  const Grid g({7, 6, 5}, 0.1, Vec3(0.3, -0.1, 0.2), {W, W, W}, 2);
  Eigen::Matrix3d A;
  A << 0.3, -1.2, 0.7, 2.0, 0.1, -0.4, -0.6, 0.9, 1.5;
  const Vec3 b(0.2, -0.5, 1.1);
  std::vector<double> u[3];
  for (int d = 0; d < 3; ++d) u[d] = sample_everywhere(g, Vec3(0.5, 0.5, 0.5), [&](const Vec3& x) { return (A * x + b)[d]; });
  const Vec3 curl(A(2, 1) - A(1, 2), A(0, 2) - A(2, 0), A(1, 0) - A(0, 1));
  for (const Vec3& x : random_points(g, 100, 5)) EXPECT_LT((interpolate_curl(g, u[0], u[1], u[2], x) - curl).norm(), 1e-12);
}

TEST(Interpolation, ReproducesUniformFlowUpToTheWalls) {
  // Periodic x, walls in y and z: a uniform flow along x, with the ghosts the grid fills.
  const Grid g({6, 5, 4}, 0.05, Vec3(0.0, 0.0, 0.0), {P, W, W}, 2);
  std::vector<double> u[3] = {g.make_field(0.0), g.make_field(0.0), g.make_field(0.0)};
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) u[0][g.index(i, j, k)] = 0.7;
  for (int d = 0; d < 3; ++d) g.fill_face_ghosts(u[d], d);
  for (const Vec3& x : random_points(g, 300, 5))
    EXPECT_LT((interpolate_velocity(g, u[0], u[1], u[2], x) - Vec3(0.7, 0, 0)).norm(), 1e-14);
  // Fully periodic: all three components uniform.
  const Grid q({6, 5, 4}, 0.05, Vec3(1.0, 2.0, 3.0), {P, P, P}, 2);
  const Vec3 U(0.7, -0.2, 1.3);
  std::vector<double> v[3];
  for (int d = 0; d < 3; ++d) {
    v[d] = q.make_field(0.0);
    for (int k = 0; k < q.nz(); ++k)
      for (int j = 0; j < q.ny(); ++j)
        for (int i = 0; i < q.nx(); ++i) v[d][q.index(i, j, k)] = U[d];
    q.fill_face_ghosts(v[d], d);
  }
  for (const Vec3& x : random_points(q, 300, 6))
    EXPECT_LT((interpolate_velocity(q, v[0], v[1], v[2], x) - U).norm(), 1e-14);
}

TEST(Interpolation, PeriodicAxisWraps) {
  const Grid g({6, 5, 4}, 0.1, Vec3(-0.2, 0.0, 0.0), {P, W, W}, 2);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto f = g.make_field();
  std::vector<double> ux = g.make_field(), zero = g.make_field();
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        f[g.index(i, j, k)] = u(rng);
        ux[g.index(i, j, k)] = u(rng);
      }
  g.fill_ghosts(f);
  g.fill_face_ghosts(ux, 0);
  const double L = g.extent()[0], h = g.h();
  const Vec3 c = g.cell_centre(0, 2, 1);  // at a cell centre in y and z: only x interpolates
  // A quarter cell inside the low boundary: between the centres of cells n-1 (via the ghost) and 0.
  const Vec3 x(g.origin()[0] + 0.25 * h, c[1], c[2]);
  EXPECT_NEAR(interpolate_cell(g, f, x), 0.25 * f[g.index(5, 2, 1)] + 0.75 * f[g.index(0, 2, 1)], 1e-14);
  for (double shift : {L, -L, 3 * L})
    EXPECT_NEAR(interpolate_cell(g, f, x + Vec3(shift, 0, 0)), interpolate_cell(g, f, x), 1e-14);
  // The x-velocity a quarter cell below x = L: between face n-1 and face n = face 0.
  const Vec3 y(g.origin()[0] + L - 0.25 * h, c[1], c[2]);
  const double expected = 0.25 * ux[g.index(5, 2, 1)] + 0.75 * ux[g.index(0, 2, 1)];
  EXPECT_NEAR(interpolate_velocity(g, ux, zero, zero, y)[0], expected, 1e-14);
  EXPECT_NEAR(interpolate_velocity(g, ux, zero, zero, y - Vec3(L, 0, 0))[0], expected, 1e-14);
}

TEST(Interpolation, ClampsPointsIntoThePaddedBox) {
  const Grid g({4, 4, 4}, 1.0, Vec3::Zero(), {W, W, W}, 2);
  const auto f = sample_everywhere(g, Vec3(0.5, 0.5, 0.5), [](const Vec3& x) { return x[0] + 10 * x[1] + 100 * x[2]; });
  // Far beyond the high x wall: the last padded centre, x = 4 + 2 - 0.5.
  EXPECT_NEAR(interpolate_cell(g, f, Vec3(50.0, 1.5, 2.5)), 5.5 + 15 + 250, 1e-12);
  EXPECT_NEAR(interpolate_cell(g, f, Vec3(-50.0, 1.5, 2.5)), -1.5 + 15 + 250, 1e-12);
  EXPECT_TRUE(std::isfinite(interpolate_gradient(g, f, Vec3(-50.0, 90.0, 2.5)).norm()));
}
