#include "dem/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

namespace demvof::dem {

std::vector<Vec3> lattice_positions(const LatticeSpec& s) {
  std::vector<Vec3> x;
  x.reserve(static_cast<std::size_t>(s.count[0]) * s.count[1] * s.count[2]);
  for (int k = 0; k < s.count[2]; ++k)
    for (int j = 0; j < s.count[1]; ++j)
      for (int i = 0; i < s.count[0]; ++i) x.push_back(s.first + s.spacing * Vec3(i, j, k));
  return x;
}

std::vector<Vec3> random_fill_positions(const RandomFillSpec& s, long max_attempts_per_particle) {
  std::mt19937_64 rng(s.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cell = 2.0 * s.radius;  // one sphere centre per cell at most
  auto key = [&](const Vec3& p) {
    const auto cx = static_cast<std::int64_t>(std::floor((p[0] - s.lower[0]) / cell));
    const auto cy = static_cast<std::int64_t>(std::floor((p[1] - s.lower[1]) / cell));
    const auto cz = static_cast<std::int64_t>(std::floor((p[2] - s.lower[2]) / cell));
    return std::array<std::int64_t, 3>{cx, cy, cz};
  };
  auto hash = [](const std::array<std::int64_t, 3>& k) { return (k[0] * 73856093) ^ (k[1] * 19349663) ^ (k[2] * 83492791); };
  std::unordered_multimap<std::int64_t, std::size_t> grid;
  std::vector<Vec3> x;
  x.reserve(static_cast<std::size_t>(s.count));
  const Vec3 span = s.upper - s.lower;
  long attempts = 0, misses = 0;
  const long budget = max_attempts_per_particle * std::max(1L, s.count);
  // A long run of misses means the box is jammed (random sequential addition saturates
  // near a solid fraction of 0.38): stop instead of exhausting the budget.
  constexpr long kJammed = 50000;
  while (static_cast<long>(x.size()) < s.count && attempts < budget && misses < kJammed) {
    ++attempts;
    ++misses;
    const Vec3 p = s.lower + Vec3(u(rng) * span[0], u(rng) * span[1], u(rng) * span[2]);
    if (s.accept && !s.accept(p)) continue;
    const auto k = key(p);
    bool free = true;
    for (std::int64_t dz = -1; dz <= 1 && free; ++dz)
      for (std::int64_t dy = -1; dy <= 1 && free; ++dy)
        for (std::int64_t dx = -1; dx <= 1 && free; ++dx) {
          const auto range = grid.equal_range(hash({k[0] + dx, k[1] + dy, k[2] + dz}));
          for (auto it = range.first; it != range.second; ++it)
            if ((x[it->second] - p).squaredNorm() < 4.0 * s.radius * s.radius) {
              free = false;
              break;
            }
        }
    if (!free) continue;
    grid.emplace(hash(k), x.size());
    x.push_back(p);
    misses = 0;
  }
  return x;
}

std::vector<double> height_bands(const std::vector<Vec3>& x) {
  if (x.empty()) return {};
  double lo = x[0][2], hi = x[0][2];
  for (const auto& p : x) lo = std::min(lo, p[2]), hi = std::max(hi, p[2]);
  std::vector<double> band(x.size());
  const double third = (hi - lo) / 3.0;
  for (std::size_t i = 0; i < x.size(); ++i)
    band[i] = third > 0 ? std::min(2.0, std::floor((x[i][2] - lo) / third)) : 0.0;
  return band;
}

}  // namespace demvof::dem
