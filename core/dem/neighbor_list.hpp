#pragma once
// Verlet neighbour list with a skin, built by linked cells. A *half* list: pair (i, j)
// is stored once, in the row of the lower slot, so each contact is evaluated once (the
// force loop writes the partner's reaction directly when its thread owns the partner's
// slot, else into a spill list applied after the loop: no atomics).
// Contact history (tangential spring, rolling spring) lives with the list entry, from
// the row owner's side, and is carried over a rebuild, matched by particle id; a pair
// whose owner changed with a reordering gets the negated history.
#include <cstddef>
#include <vector>

#include "dem/particles.hpp"
#include "dem/periodic_box.hpp"

namespace demvof::dem {

/// Values of contact history per wall contact, and per list entry with the EPSD rolling
/// model: tangential displacement (3) and rolling spring torque (3). Without a rolling
/// spring a list entry keeps the first 3 only (NeighborList::set_history_stride): the
/// history is the force loop's largest stream of memory.
constexpr int kHistory = 6;
constexpr int kTangentialHistory = 3;

class NeighborList {
 public:
  /// Periodic sides: linked cells wrap and distances are to the nearest image. Set
  /// before the first build; positions must lie in the box along periodic axes.
  void set_periodic(const PeriodicBox& box) { box_ = box; }
  const PeriodicBox& box() const { return box_; }
  /// History values per entry (kHistory or kTangentialHistory); before the first build.
  void set_history_stride(int values) { stride_ = values; }
  int history_stride() const { return stride_; }
  /// Build for all particles, keeping the history of pairs that were already listed.
  /// `previous_slot[s]`: slot that particle s had at the last build (identity unless
  /// the arrays were reordered since).
  void build(const ParticleArrays& p, double skin, const std::vector<std::size_t>& previous_slot);
  /// Whether the last build was for these particles (same count); else rebuild.
  bool built_for(const ParticleArrays& p) const { return builds_ > 0 && x_at_build_.size() == p.x.size(); }
  /// Whether the sphere of slot i, now at x, is more than half the skin from where it
  /// stood at the build: then the list must be rebuilt (the engine checks it as it
  /// drifts the spheres; built_for must hold).
  bool moved_beyond_half_skin(const double* x, std::size_t i) const {
    double r[3] = {x[0] - x_at_build_[3 * i], x[1] - x_at_build_[3 * i + 1], x[2] - x_at_build_[3 * i + 2]};
    box_.nearest_image(r);  // a sphere wrapped through a periodic side has not moved a period
    return r[0] * r[0] + r[1] * r[1] + r[2] * r[2] > 0.25 * skin_ * skin_;
  }
  /// Slots in linked-cell order (for reordering the arrays); cell size as for the list.
  static std::vector<std::size_t> cell_order(const ParticleArrays& p, double cell_size, const PeriodicBox& box = {});

  std::size_t begin(std::size_t i) const { return offsets_[i]; }
  std::size_t end(std::size_t i) const { return offsets_[i + 1]; }
  std::size_t neighbor(std::size_t k) const { return neighbors_[k]; }
  std::size_t entries() const { return neighbors_.size(); }
  /// Whether entry k's pair touched at the last force evaluation (its Rows::holds flag).
  bool in_contact(std::size_t k) const { return holds_[k] != 0; }
  /// The list's arrays for the force loop, as raw pointers it holds in registers
  /// (accessors' loads through the list would be repeated after every byte store: a
  /// char store may alias anything).
  struct Rows {
    const std::size_t* offsets;    ///< row i is entries offsets[i] .. offsets[i + 1]
    const std::size_t* neighbors;  ///< per entry: the partner's slot
    double* history;               ///< per entry: history_stride() values
    /// per entry: whether its history may be non-zero (set for a contact, cleared with
    /// its history), so an entry out of contact is zeroed once and then not touched
    unsigned char* holds;
  };
  Rows rows() { return {offsets_.data(), neighbors_.data(), history_.data(), holds_.data()}; }
  long builds() const { return builds_; }
  double skin() const { return skin_; }
  /// Positions at the last build (no sphere is more than skin/2 from its own until the
  /// next one).
  const std::vector<double>& positions_at_build() const { return x_at_build_; }

  /// Raw arrays for checkpoints (the history must survive a restart).
  std::vector<double> serialize() const;
  void deserialize(const std::vector<double>& data, std::size_t particles);

 private:
  void mark_held_history();
  std::vector<std::size_t> offsets_{0};
  std::vector<std::size_t> neighbors_;
  std::vector<double> neighbor_ids_;  // id of each listed neighbour, for history matching
  std::vector<double> history_;
  std::vector<unsigned char> holds_;  // per entry: history possibly non-zero
  std::vector<double> x_at_build_;
  int stride_ = kHistory;
  double skin_ = 0.0;
  long builds_ = 0;
  PeriodicBox box_;
};

}  // namespace demvof::dem
