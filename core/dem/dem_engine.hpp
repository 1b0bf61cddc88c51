#pragma once
// The DEM engine: spheres, walls, neighbour list and the velocity-Verlet step.
// Independent of the case file (dem_module.cpp builds it from one) so that tests and
// benchmarks drive it directly.
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/aligned_allocator.hpp"
#include "dem/basset_history.hpp"
#include "dem/contact_parameters.hpp"
#include "dem/half_kick.hpp"
#include "dem/hertz_mindlin.hpp"
#include "dem/near_pair_walk.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace demvof::dem {

/// A checkpoint whose per-particle state blocks (the Basset history, the coupling's
/// self-induced velocity) have another layout than this engine's: the case changed a
/// setting the checkpoint depends on. `block` says which, for the caller to name the key.
class CheckpointLayoutMismatch : public std::invalid_argument {
 public:
  enum class Block { basset, self_induced };
  CheckpointLayoutMismatch(Block block, const std::string& what) : std::invalid_argument(what), block_(block) {}
  Block block() const { return block_; }

 private:
  Block block_;
};

struct EngineSettings {
  Material particle;   ///< the material of type 0 (and of all, when `types` is empty)
  Material wall;
  Interaction particle_particle;
  Interaction particle_wall;
  /// Several particle types: each type's material, the interaction of each pair of types
  /// (types x types, symmetric, row-major) and of each type with the walls. Empty: one
  /// type, `particle`, with `particle_particle` and `particle_wall`.
  std::vector<Material> types;
  std::vector<Interaction> pair_interactions, wall_interactions;
  RollingModel rolling_model = RollingModel::cdt;
  double rolling_damping = 0.0;
  Vec3 gravity = Vec3(0, 0, -9.81);
  double skin = 0.0;           ///< absolute (m); 0: a quarter of the largest diameter
  int reorder_every = 20;      ///< neighbour rebuilds between reorderings by cell
  /// Near lists (Engine::near_): the force loop tests only the listed pairs that may
  /// touch soon. The same contacts in the same order, so the same results bit for bit;
  /// off only to compare.
  bool near_lists = true;
  /// The first half kick inside the force loop, ahead of its rows (Engine::step), where
  /// the last step bounded the spheres within half the skin. The same operations, so the
  /// same results bit for bit; off only to compare.
  bool drift_in_force_loop = true;
  /// In Engine::run: a step's second half kick left to the next step's force loop, done
  /// there with that step's first (KickPart::both), where a bound of the accelerations
  /// keeps the drift within half the skin. The same operations, so the same results bit
  /// for bit; off only to compare.
  bool fuse_half_kicks = true;
  PeriodicBox periodic;        ///< periodic sides (none by default)
};

/// The particles' contact load on a wall: force, and moment about the wall's point.
struct WallLoad {
  Vec3 force = Vec3::Zero();
  Vec3 torque = Vec3::Zero();
};

struct StepStats {
  long contacts = 0;        ///< particle-particle contacts (each counted once)
  long wall_contacts = 0;
  double max_overlap = 0.0; ///< largest overlap / diameter
};

class Engine {
 public:
  explicit Engine(EngineSettings s);

  /// Add a sphere (at rest in rotation); returns its slot. Before the run: call
  /// prepare() after the last one. During the run (rain) it joins at the next step.
  std::size_t add(const Vec3& x, double radius, double id, double band, const Vec3& v = Vec3::Zero(), int type = 0);
  int type_count() const { return static_cast<int>(materials_.size()); }
  const Material& material(int type) const { return materials_[static_cast<std::size_t>(type)]; }
  void add_wall(const Wall& w);
  const std::vector<Wall>& walls() const { return walls_; }
  static constexpr std::size_t kMaxWalls = 16;
  /// Whether a sphere of radius r at x touches no wall and lies in none (insertion).
  bool clear_of_walls(const Vec3& x, double r) const;
  /// The time the walls stand at (turning walls: angle omega t). step() advances it; a
  /// module sets it from the simulation's clock before each step (restarts included).
  void set_time(double t);
  double time() const { return time_; }
  /// Per wall, the particles' load at the last force evaluation.
  const std::vector<WallLoad>& wall_loads() const { return wall_loads_; }
  /// Build the neighbour list and the initial forces (needed once before step()).
  void prepare(double dt);
  /// One velocity-Verlet step. With fluid coupling on, each half-kick also applies the
  /// particles' fluid_force and relaxes v towards fluid_velocity with drag_beta,
  /// implicitly (v' = (v + h/M (F + F_fluid + beta u_f)) / (1 + h beta/M)), so a response
  /// time beta/M below the step is stable; M = m + added_mass (virtual mass).
  void step(double dt);
  /// `steps` calls of step(dt), the same bits: nothing reads the spheres between them, so
  /// a step's second half kick may wait for the next step's force loop, which does it with
  /// that step's first in one pass over the spheres (fuse_half_kicks). The last one is
  /// done before it returns.
  void run(long steps, double dt);
  void set_fluid_coupling(bool on) { fluid_coupled_ = on; }
  /// The Basset history force with this kernel (fluid coupling only): each particle's
  /// basset_coefficient K, its history kept here (and in checkpoints), its impulse added
  /// to history_impulse.
  void enable_basset(InverseSqrtKernel kernel);
  const BassetHistory* basset() const { return basset_.get(); }
  bool fluid_coupled() const { return fluid_coupled_; }

  /// Writable: what is written may change the next step's drift, so the last step's
  /// forecast of it is dropped (the next step kicks before its force loop), and the
  /// masses and radii, so the next force loop looks again whether they are those of the
  /// radii and all of one radius (the kernel's paths, find_mass_formula).
  ParticleArrays& particles() {
    forecast_.valid = false;
    masses_unchecked_ = true;  // (masses and radii may change: looked at again before the next forces)
    return p_;
  }
  const ParticleArrays& particles() const { return p_; }
  const EngineSettings& settings() const { return s_; }
  const PairConstants& pair_constants(int a = 0, int b = 0) const {
    return pp_[static_cast<std::size_t>(a * type_count() + b)];
  }
  const PairConstants& wall_constants(int a = 0) const { return pw_[static_cast<std::size_t>(a)]; }
  const StepStats& stats() const { return stats_; }
  long neighbor_builds() const { return list_.builds(); }
  /// Pairs in the neighbour list (each once).
  std::size_t neighbor_pairs() const { return list_.entries(); }
  /// Sphere-wall pairs the force loop checks until the next build (the screened walls'
  /// candidates and every sphere for an unscreened one).
  std::size_t wall_candidate_pairs() const { return wall_row_start_.empty() ? 0 : wall_row_start_.back(); }
  /// Per sphere, its contacts (spheres and walls) at the last force evaluation, from the
  /// list's flags and the walls' (counted when asked for, not in the force loop).
  std::vector<double> contact_counts() const;
  /// Pairs in the near lists (each once; 0 when they are off or not made yet).
  std::size_t near_pairs() const;
  /// Near lists made since the engine was prepared.
  long near_list_builds() const { return near_builds_; }
  /// Steps whose first half kick ran in the force loop (drift_in_force_loop).
  long drifts_in_force_loop() const { return drifts_in_loop_; }
  /// Steps of run() whose force loop also did the last step's second half kick.
  long fused_half_kicks() const { return fused_kicks_; }
  /// The most contacts a sphere can have until the next build, list partners and
  /// candidate walls: the K of the bound that lets run() fuse the half kicks (theory D-6b).
  std::size_t contacts_bound() const { return max_list_degree_ + max_candidate_walls_; }
  /// The near lists' margin: pairs closer than it beyond contact are in them (m).
  double near_margin() const { return kNearMarginOfSkin * skin_; }
  static constexpr double kNearMarginOfSkin = 0.25;

  /// Default and largest accepted DEM step as fractions of the Rayleigh time. Measured
  /// over the arrival phase of the contact (docs/validation.md 3): restitution within
  /// 1.7 % at 0.1 T_R for e >= 0.5, but up to 4.4 % off at e = 0.2; within 1.7 % at
  /// 0.05 T_R down to e = 0.2. The default fraction is therefore 0.1, or 0.05 when some
  /// restitution lies below 0.5.
  static constexpr double kDefaultRayleighFraction = 0.1;
  static constexpr double kLowRestitutionFraction = 0.05;
  static constexpr double kLowRestitution = 0.5;
  static double default_rayleigh_fraction(double smallest_restitution) {
    return smallest_restitution < kLowRestitution ? kLowRestitutionFraction : kDefaultRayleighFraction;
  }
  static constexpr double kMaxRayleighFraction = 0.25;
  /// Smallest Rayleigh time over the particles (the DEM step is a fraction of it).
  double rayleigh_time() const;
  double kinetic_energy() const;
  /// Root-mean-square translational speed (the "at rest" criterion of settling).
  double rms_speed() const;
  /// Elastic energy stored in the normal Hertz springs, 8/15 E* sqrt(R*) d^(5/2).
  double contact_energy() const;

  std::vector<double> serialize() const;
  /// Throws CheckpointLayoutMismatch when a per-particle state block's layout differs.
  void deserialize(const std::vector<double>& data);

 private:
  /// drift: the step's first half kick in the loop, ahead of the rows (DriftAhead);
  /// both: the last step's second with it (KickPart::both).
  void compute_forces(double dt, bool drift = false, bool both = false);
  // compute_forces in its parts (force_pass.cpp): one thread's chunk of a pass
  struct ForcePass;
  void begin_chunk(ForcePass& fp);
  void pair_rows(ForcePass& fp);
  void flush_pairs(ForcePass& fp, int lanes);
  void wall_rows(ForcePass& fp);
  void flush_walls(ForcePass& fp);
  void keep_near_pairs(ForcePass& fp);
  void apply_spills(const ForcePass& fp);
  /// One step; more: another follows in the same run(), which may do this one's second
  /// half kick (fuse_next).
  void advance(double dt, bool more);
  /// Whether the next step of a run may do this step's second half kick in its force
  /// loop: the bound of its drift (pending_bound_) within half the skin.
  bool fuse_next(double dt);
  /// The near lists' springs and flags back into the neighbour list, where they are
  /// live (near_springs_live_); the state is the same, only where it is kept.
  void sync_near_springs() const;
  /// The same for the walls: wall_springs_ back into wall_history_.
  void sync_wall_springs() const;
  /// f(wall, slot, s) for each wall of each wall row, in the loop's order: its springs
  /// are wall_history_[wall] at the slot and wall_springs_ at place s.
  template <class F>
  void for_each_wall_spring(F&& f) const;
  /// Build the list anew; `reorder`: also permute the arrays into cell order when due
  /// (never on a restart, whose per-particle state of other modules is in the checkpoint's order).
  void rebuild(bool reorder = true);
  /// Per particle, the walls within reach until the next rebuild.
  void find_wall_candidates();
  /// The force loop's work before each row (row_work_), from the list and its build
  /// positions: the threads' chunks are equal shares of it.
  void estimate_row_work();
  /// v += half_dt F/m, w += half_dt T/I, and with Drift also x += dt v; with Drift,
  /// returns whether the neighbour list must be rebuilt before the forces.
  template <bool Drift>
  bool kick(double half_dt, double dt);
  /// The motion record of slot i: the prediction dv_end, dw_end, mass, inertia.
  void store_motion(std::size_t i, const double* dv_end, const double* dw_end);
  /// Periodic sides: positions back into the box after a drift.
  void wrap_positions();

  EngineSettings s_;
  std::vector<Material> materials_;    // per type
  std::vector<PairConstants> pp_, pw_;  // per pair of types (row-major), per type with the walls
  ParticleArrays p_;
  std::vector<Wall> walls_;
  // mutable: while the near lists hold the live springs of their pairs (near_springs_live_)
  // the list's copies are stale, and its const readers (contact_counts, serialize) first
  // have sync_near_springs write them back
  mutable NeighborList list_;
  // per wall, per particle: kHistory values (checkpoints keep them particle by
  // particle). mutable: while the force loop's copies (wall_springs_) are live, these
  // are stale, and const readers (serialize) first have sync_wall_springs write them back
  mutable std::vector<std::vector<double>> wall_history_;
  // per slot: what the contact kernel reads of the sphere (contact_batch.hpp, motion::),
  // written by the first half kick; not in checkpoints (the kick writes it anew)
  std::vector<double, AlignedAllocator<double>> motion_;
  // An upper bound of the spheres' largest distance from their positions at the list's
  // build (m): 0 at a build, the exact largest after each first half kick that checks it,
  // else grown by each drift's largest step (and kDriftRounding of the skin for the
  // rounding of the positions: enough for coordinates up to about a thousand metres).
  double skin_drift_ = std::numeric_limits<double>::infinity();
  static constexpr double kDriftRounding = 1e-9;
  /// The bound after a drift whose largest step is `step`, from the bound `from`.
  double skin_drift_after(double from, double step) const { return from + step * (1.0 + 1e-12) + kDriftRounding * list_.skin(); }
  // the second half kick's forecast of the next step's first (half_kick.hpp): valid when
  // skin_drift_ and that drift's largest step stay within half the skin, for that step
  // if it takes the same dt on the same spheres with nothing written between
  struct DriftForecast {
    bool valid = false;
    double dt = 0.0;
    std::size_t spheres = 0;
    double v2_max = 0.0;  ///< the next drift's largest speed squared
    double bound = 0.0;   ///< skin_drift_ after it
  } forecast_;
  // per thread of the force loop, ascending: the slots of its chunk that rows of lower
  // chunks read (the first half kick moves them before the loop, compute_forces); for
  // early_threads_ threads and this list (0: to be found)
  std::vector<std::vector<std::size_t>> early_;
  int early_threads_ = 0;
  void find_early_slots(const std::vector<std::size_t>& bounds);
  /// The first slot of thread t's chunk in the force loop (of nthreads): equal shares of
  /// the estimated work (estimate_row_work), not equal numbers of spheres.
  std::size_t chunk_start(int t, int nthreads) const;
  long drifts_in_loop_ = 0;
  // For run()'s fused half kicks (fuse_next): this step's second half kick is left to the
  // next force loop; the bounds of that drift's largest speed and of skin_drift_ after it
  bool kick_pending_ = false;
  double pending_speed_ = 0.0, pending_bound_ = 0.0;
  long fused_kicks_ = 0;
  // the last drift's largest speed squared; the largest |F|^2 of the last force loop's
  // contacts (spheres and walls); the largest drift speed squared of a loop that drifted
  double drift_v2_max_ = 0.0, force2_max_ = 0.0, loop_v2_max_ = 0.0;
  // the most contacts a sphere can have until the next build (list partners, at rebuild,
  // and candidate walls, at find_wall_candidates); the smallest mass (at run())
  std::size_t max_list_degree_ = 0, max_candidate_walls_ = 0;
  double mass_min_ = 0.0;
  // one type, and every sphere's mass and inertia add()'s for its radius: the density's
  // 4/3 pi rho (SphereState::mass_per_cubed_radius), else 0; found at each build
  double mass_per_cubed_radius_ = 0.0;
  // and with it, every sphere's radius where they are all the same (uniform_radius: the
  // kernel then takes another path, of other bits, so the writable particles() only marks
  // them unchecked and the next force loop looks again, finding what it found before
  // where nothing changed)
  double uniform_radius_ = 0.0;
  bool masses_unchecked_ = false;
  void find_mass_formula();
  /// max_list_degree_ from the list (at each build and after a restart).
  void find_list_degree();
  /// What the half kicks read and write: the particle arrays and the motion records
  /// (find_mass_formula must have run since the arrays were last opened for writing).
  HalfKick kick_arrays();
  /// The half kick without a fluid (half_kick.hpp), on equal shares of the slots.
  DriftSums kick_spheres(double half_dt, double dt, KickPart part);
  struct Spill {
    std::size_t slot;
    Vec3 force, torque;
  };
  std::vector<std::vector<Spill>> spills_;  // per thread: reactions on other threads' slots
  std::vector<std::uint16_t> wall_mask_;    // per particle: walls in contact at the last step
  std::vector<WallLoad> thread_loads_, wall_loads_;  // per thread and wall; per wall
  double time_ = 0.0;
  // per particle: walls it may touch before the next rebuild (find_wall_candidates;
  // cleared when a wall is added)
  std::vector<std::uint16_t> wall_candidates_;
  // the slots with a candidate wall or a wall contact, ascending (find_wall_candidates)
  std::vector<std::uint32_t> wall_rows_;
  // per wall row: the walls the force loop checks (candidates and contacts), and where
  // its springs start in wall_springs_ (one value more: the end)
  std::vector<std::uint32_t> wall_row_bits_, wall_row_start_;
  // The wall contacts' springs in the force loop's order, kHistory values for each of a
  // wall row's walls in turn: read as a stream. Kept by slot (wall_history_), a wall's
  // spheres lie apart in the arrays, and the loop waited for each of their lines. Live
  // from find_wall_candidates until sync_wall_springs writes them back.
  std::vector<double> wall_springs_;
  mutable bool wall_springs_live_ = false;
  // prefix sums over the rows of the force loop's estimated work (estimate_row_work):
  // n + 1 values, or empty until the list is built
  std::vector<double> row_work_;
  StepStats stats_;
  // Near lists, one per thread for the rows of its chunk: of the neighbour list's pairs,
  // those closer than near_margin() beyond contact when they were made, in the force
  // loop's order (rows downwards), with each row's count. A pair left out cannot touch
  // until some sphere has moved half the margin: near_drift_, the sum over the steps of
  // the largest step of any sphere, bounds that. In the benchmark's settled bed 3.4 of a
  // sphere's 4.7 listed pairs are in them (3 % faster).
  // Each near pair keeps its springs and its contact flag here, in the loop's order, so
  // that the loop reads them as a stream: read through the pair's list entry, scattered
  // over the list's history, they were the loop's most waited-for loads. They are the
  // live copies from the pass that makes the lists until sync_near_springs writes them
  // back into the list (before the list is rebuilt, read whole or saved).
  struct NearRows {
    std::size_t lo = 0, hi = 0, size = 0;  ///< the chunk it was made for; its pairs
    std::vector<std::uint32_t> partner;    ///< per pair: its partner (the higher slot)
    std::vector<std::uint32_t> slot;       ///< per pair: its row's sphere (descending)
    std::vector<std::uint32_t> entry;      ///< per pair: its list entry (where its springs go back)
    std::vector<double> springs;           ///< per pair: the list's history_stride() values
    std::vector<unsigned char> holds;      ///< per pair: the list's holds flag
  };
  std::vector<NearRows> near_;
  mutable bool near_springs_live_ = false;  // the near lists hold their pairs' springs
  double near_drift_ = 0.0;
  bool near_valid_ = false;
  bool near_refresh_ = false;  // this force evaluation makes them anew (shared by the threads)
  long near_builds_ = 0;
  double skin_ = 0.0;
  long rebuilds_since_reorder_ = 0;
  bool prepared_ = false;
  bool fluid_coupled_ = false;
  std::unique_ptr<BassetHistory> basset_;
};

/// The six faces of the box [lower, upper] as walls facing inwards.
void add_box_walls(Engine& engine, const Vec3& lower, const Vec3& upper);

}  // namespace demvof::dem
