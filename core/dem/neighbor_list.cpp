#include "dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <omp.h>
#include <utility>
#include <stdexcept>

namespace demvof::dem {

namespace {
struct CellGrid {
  double lo[3], size[3];
  long n[3];
  bool periodic[3];
  std::vector<long> cell_of;       // per particle
  std::vector<std::size_t> start;  // per cell, into sorted
  std::vector<std::size_t> sorted;

  CellGrid(const ParticleArrays& p, double cs, const PeriodicBox& box) {
    const std::size_t np = p.size();
    double hi[3];
    for (int d = 0; d < 3; ++d) lo[d] = hi[d] = np ? p.x[d] : 0.0;
    for (std::size_t i = 0; i < np; ++i)
      for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p.x[3 * i + d]), hi[d] = std::max(hi[d], p.x[3 * i + d]);
    for (int d = 0; d < 3; ++d) {
      periodic[d] = box.on[d];
      if (periodic[d]) {
        // cells tile the period exactly (at least the cut-off wide), so they wrap
        lo[d] = box.lower[d];
        n[d] = std::max(1L, static_cast<long>(box.length[d] / cs));
        size[d] = box.length[d] / static_cast<double>(n[d]);
      } else {
        n[d] = std::max(1L, static_cast<long>((hi[d] - lo[d]) / cs) + 1);
        size[d] = cs;
      }
    }
    const long ncell = n[0] * n[1] * n[2];
    cell_of.resize(np);
    std::vector<std::size_t> count(static_cast<std::size_t>(ncell) + 1, 0);
    for (std::size_t i = 0; i < np; ++i) {
      long c[3];
      for (int d = 0; d < 3; ++d)
        c[d] = std::clamp(static_cast<long>(std::floor((p.x[3 * i + d] - lo[d]) / size[d])), 0L, n[d] - 1);
      cell_of[i] = c[0] + n[0] * (c[1] + n[1] * c[2]);
      ++count[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    std::partial_sum(count.begin(), count.end(), count.begin());
    start = count;
    sorted.resize(np);
    std::vector<std::size_t> fill(count.begin(), count.end() - 1);
    for (std::size_t i = 0; i < np; ++i) sorted[fill[static_cast<std::size_t>(cell_of[i])]++] = i;
  }

  /// The distinct neighbour cells of cell c along axis d (c-1, c, c+1; wrapped on a
  /// periodic axis, where fewer than three cells are all visited once).
  int neighbours(int d, long c, long* out) const {
    if (periodic[d] && n[d] < 3) {
      for (long k = 0; k < n[d]; ++k) out[k] = k;
      return static_cast<int>(n[d]);
    }
    int m = 0;
    for (long k = c - 1; k <= c + 1; ++k) {
      if (periodic[d]) out[m++] = (k + n[d]) % n[d];
      else if (k >= 0 && k < n[d]) out[m++] = k;
    }
    return m;
  }
};

/// The bits of v spread to every third place (the Morton code's share of one axis).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;  // 21 bits an axis
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::size_t> NeighborList::cell_order(const ParticleArrays& p, double cell_size, const PeriodicBox& box) {
  // Cells along a Morton (Z-order) curve: the 26 neighbours of a cell lie mostly within a
  // few cells' particles in memory, whatever the shape of the packing. Row by row, the
  // cell above was a whole layer of cells away (in a flat bed of 50,000 spheres, 11,000
  // slots: megabytes of arrays between a sphere and its upper partners).
  const CellGrid grid(p, cell_size, box);
  const std::size_t np = p.size();
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed(np);
  for (std::size_t i = 0; i < np; ++i) {
    const auto c = static_cast<std::uint64_t>(grid.cell_of[i]);
    const std::uint64_t nx = static_cast<std::uint64_t>(grid.n[0]), ny = static_cast<std::uint64_t>(grid.n[1]);
    const std::uint64_t cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    keyed[i] = {spread3(cx) | spread3(cy) << 1 | spread3(cz) << 2, i};
  }
  std::sort(keyed.begin(), keyed.end());  // ties (one cell) by slot: deterministic
  std::vector<std::size_t> order(np);
  for (std::size_t i = 0; i < np; ++i) order[i] = keyed[i].second;
  return order;
}

void NeighborList::build(const ParticleArrays& p, double skin, const std::vector<std::size_t>& previous_slot) {
  const std::size_t np = p.size();
  double rmax = 0.0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  const CellGrid grid(p, 2.0 * rmax + skin, box_);

  // One pass, in parallel: each thread finds the pairs of its share of the rows (one
  // contiguous range) into a buffer of its own, with each row's count; the rows are then
  // laid out one after the other. (Counting first and finding again to fill tested each
  // pair's distance twice: a third of a build.)
  std::vector<std::size_t> count(np + 1, 0);
  // The spheres' positions and radii in cell order: a neighbour cell's candidates are
  // read as one run of memory, not gathered slot by slot.
  std::vector<double> xs(3 * np), rs(np);
#pragma omp parallel for schedule(static) if (np >= static_cast<std::size_t>(kParallelParticles))
  for (std::size_t s = 0; s < np; ++s) {
    const std::size_t j = grid.sorted[s];
    xs[3 * s] = p.x[3 * j], xs[3 * s + 1] = p.x[3 * j + 1], xs[3 * s + 2] = p.x[3 * j + 2];
    rs[s] = p.radius[j];
  }
  const bool periodic = box_.any();
  auto visit = [&](std::size_t i, auto&& emit) {
    const long ci = grid.cell_of[i];
    long cx[3], cy[3], cz[3];
    const int nx = grid.neighbours(0, ci % grid.n[0], cx), ny = grid.neighbours(1, (ci / grid.n[0]) % grid.n[1], cy),
              nz = grid.neighbours(2, ci / (grid.n[0] * grid.n[1]), cz);
    const double xi = p.x[3 * i], yi = p.x[3 * i + 1], zi = p.x[3 * i + 2], ri = p.radius[i];
    for (int a = 0; a < nz; ++a)
      for (int b = 0; b < ny; ++b)
        for (int e = 0; e < nx; ++e) {
          const auto c = static_cast<std::size_t>(cx[e] + grid.n[0] * (cy[b] + grid.n[1] * cz[a]));
          // a cell's spheres rise with their slot: from the top down to the first one not
          // above i (half list: the lower slot owns the pair)
          for (std::size_t s = grid.start[c + 1]; s-- > grid.start[c];) {
            const std::size_t j = grid.sorted[s];
            if (j <= i) break;
            double r[3] = {xi - xs[3 * s], yi - xs[3 * s + 1], zi - xs[3 * s + 2]};
            if (periodic) box_.nearest_image(r);
            const double cut = ri + rs[s] + skin;
            if (r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < cut * cut) emit(j);
          }
        }
  };
  std::vector<std::vector<std::size_t>> partners;  // per thread: its rows' partners, in order
  const auto share = [np](std::size_t t, std::size_t threads) { return np * t / threads; };
#pragma omp parallel if (np >= static_cast<std::size_t>(kParallelParticles))
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads()), t = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    partners.resize(threads);
    std::vector<std::size_t>& mine = partners[t];
    const std::size_t lo = share(t, threads), hi = share(t + 1, threads);
    mine.reserve(offsets_.size() == np + 1 ? offsets_[hi] - offsets_[lo] + (hi - lo) : 8 * (hi - lo));  // (the last build's rows, and room)
    for (std::size_t i = lo; i < hi; ++i) {
      const std::size_t before = mine.size();
      visit(i, [&](std::size_t j) { mine.push_back(j); });
      count[i + 1] = mine.size() - before;
    }
  }
  std::vector<std::size_t> offsets(np + 1);
  std::partial_sum(count.begin(), count.end(), offsets.begin());
  std::vector<std::size_t> neighbors(offsets[np]);
  for (std::size_t t = 0; t < partners.size(); ++t)
    std::copy(partners[t].begin(), partners[t].end(), neighbors.begin() + static_cast<long>(offsets[share(t, partners.size())]));
  const auto hs = static_cast<std::size_t>(stride_);
  std::vector<double> ids(offsets[np]), history(hs * offsets[np], 0.0);
  // previous_slot[s] >= the old row count marks a particle added since (no history)
  const bool carry = builds_ > 0 && previous_slot.size() == np;
  const std::size_t old_rows = offsets_.size() - 1;
#pragma omp parallel for schedule(static) if (np >= static_cast<std::size_t>(kParallelParticles))
  for (std::size_t i = 0; i < np; ++i) {
    const std::size_t k = offsets[i + 1];
    // Sorted rows make the force loop's memory access ordered and the result
    // independent of the cell traversal; then copy the history of surviving pairs.
    std::sort(neighbors.begin() + static_cast<long>(offsets[i]), neighbors.begin() + static_cast<long>(k));
    for (std::size_t q = offsets[i]; q < k; ++q) ids[q] = p.id[neighbors[q]];
    if (!carry) continue;
    // history of surviving pairs: in the old row of i (same owner), or in the old row of
    // j (owner changed by a reordering: the history is seen from the other side, negated)
    const std::size_t old = previous_slot[i];
    for (std::size_t q = offsets[i]; q < k; ++q) {
      bool found = false;
      if (old < old_rows)
        for (std::size_t o = offsets_[old]; o < offsets_[old + 1]; ++o)
        if (neighbor_ids_[o] == ids[q]) {
          std::copy(&history_[hs * o], &history_[hs * o] + hs, &history[hs * q]);
          found = true;
          break;
        }
      if (found) continue;
      const std::size_t oldj = previous_slot[neighbors[q]];
      if (oldj >= old_rows) continue;
      for (std::size_t o = offsets_[oldj]; o < offsets_[oldj + 1]; ++o)
        if (neighbor_ids_[o] == p.id[i]) {
          for (std::size_t h = 0; h < hs; ++h) history[hs * q + h] = -history_[hs * o + h];
          break;
        }
    }
  }
  offsets_.swap(offsets);
  neighbors_.swap(neighbors);
  neighbor_ids_.swap(ids);
  history_.swap(history);
  mark_held_history();
  x_at_build_ = p.x;
  skin_ = skin;
  ++builds_;
}

void NeighborList::mark_held_history() {
  const auto hs = static_cast<std::size_t>(stride_);
  holds_.assign(neighbors_.size(), 0);
  for (std::size_t e = 0; e < neighbors_.size(); ++e)
    for (std::size_t h = 0; h < hs; ++h)
      if (history_[hs * e + h] != 0.0) holds_[e] = 1;
}

std::vector<double> NeighborList::serialize() const {
  // [np, entries, skin, builds, offsets..., neighbors..., ids..., history..., x_at_build...]
  std::vector<double> d;
  const std::size_t np = offsets_.size() - 1;
  d.push_back(static_cast<double>(np));
  d.push_back(static_cast<double>(neighbors_.size()));
  d.push_back(skin_);
  d.push_back(static_cast<double>(builds_));
  for (auto o : offsets_) d.push_back(static_cast<double>(o));
  for (auto nb : neighbors_) d.push_back(static_cast<double>(nb));
  d.insert(d.end(), neighbor_ids_.begin(), neighbor_ids_.end());
  d.insert(d.end(), history_.begin(), history_.end());
  d.insert(d.end(), x_at_build_.begin(), x_at_build_.end());
  return d;
}

void NeighborList::deserialize(const std::vector<double>& d, std::size_t particles) {
  const auto np = static_cast<std::size_t>(d.at(0)), ne = static_cast<std::size_t>(d.at(1));
  if (np != particles) throw std::runtime_error("neighbour list does not match the particles");
  skin_ = d[2];
  builds_ = static_cast<long>(d[3]);
  std::size_t k = 4;
  offsets_.resize(np + 1);
  for (auto& o : offsets_) o = static_cast<std::size_t>(d[k++]);
  neighbors_.resize(ne);
  for (auto& nb : neighbors_) nb = static_cast<std::size_t>(d[k++]);
  neighbor_ids_.assign(d.begin() + static_cast<long>(k), d.begin() + static_cast<long>(k + ne));
  k += ne;
  // the stride it was written with (a run with the other rolling model keeps the
  // tangential part, and the rolling springs start relaxed or are dropped)
  const std::size_t rest = d.size() - k - 3 * np;
  const std::size_t stored = ne > 0 ? rest / ne : static_cast<std::size_t>(stride_);
  if (ne > 0 && (stored * ne != rest || (stored != kHistory && stored != kTangentialHistory)))
    throw std::runtime_error("neighbour list history in the checkpoint has an unknown layout");
  const auto hs = static_cast<std::size_t>(stride_);
  history_.assign(hs * ne, 0.0);
  for (std::size_t e = 0; e < ne; ++e)
    for (std::size_t h = 0; h < std::min(hs, stored); ++h) history_[hs * e + h] = d[k + stored * e + h];
  k += stored * ne;
  mark_held_history();
  x_at_build_.assign(d.begin() + static_cast<long>(k), d.begin() + static_cast<long>(k + 3 * np));
}

}  // namespace demvof::dem
