#pragma once
// Verlet neighbour list with a skin, built by linked cells. A *half* list: pair (i, j)
// is stored once, in the row of the lower slot, so each contact is evaluated once (the
// force loop accumulates the partner's reaction in per-thread buffers, no atomics).
// Contact history (tangential spring, rolling spring) lives with the list entry, from
// the row owner's side, and is carried over a rebuild, matched by particle id; a pair
// whose owner changed with a reordering gets the negated history.
#include <cstddef>
#include <vector>

#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"

namespace demvof::dem {

/// Values of contact history per list entry: tangential displacement (3) and rolling
/// spring torque (3).
constexpr int kHistory = 6;

class NeighborList {
 public:
  /// Periodic sides: linked cells wrap and distances are to the nearest image. Set
  /// before the first build; positions must lie in the box along periodic axes.
  void set_periodic(const PeriodicBox& box) { box_ = box; }
  /// Build for all particles, keeping the history of pairs that were already listed.
  /// `previous_slot[s]`: slot that particle s had at the last build (identity unless
  /// the arrays were reordered since).
  void build(const ParticleArrays& p, double skin, const std::vector<std::size_t>& previous_slot);
  /// True once some particle has moved more than half the skin since the last build.
  bool needs_rebuild(const ParticleArrays& p) const;
  /// Slots in linked-cell order (for reordering the arrays); cell size as for the list.
  static std::vector<std::size_t> cell_order(const ParticleArrays& p, double cell_size, const PeriodicBox& box = {});

  std::size_t begin(std::size_t i) const { return offsets_[i]; }
  std::size_t end(std::size_t i) const { return offsets_[i + 1]; }
  std::size_t neighbor(std::size_t k) const { return neighbors_[k]; }
  double* history(std::size_t k) { return &history_[kHistory * k]; }
  std::size_t entries() const { return neighbors_.size(); }
  long builds() const { return builds_; }
  double skin() const { return skin_; }

  /// Raw arrays for checkpoints (the history must survive a restart).
  std::vector<double> serialize() const;
  void deserialize(const std::vector<double>& data, std::size_t particles);

 private:
  std::vector<std::size_t> offsets_{0};
  std::vector<std::size_t> neighbors_;
  std::vector<double> neighbor_ids_;  // id of each listed neighbour, for history matching
  std::vector<double> history_;
  std::vector<double> x_at_build_;
  double skin_ = 0.0;
  long builds_ = 0;
  PeriodicBox box_;
};

}  // namespace demvof::dem
