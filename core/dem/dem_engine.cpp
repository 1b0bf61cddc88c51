#include "dem/dem_engine.hpp"

#include "dem/contact_batch.hpp"
#include "dem/contact_kernel_avx512.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

#include <omp.h>

namespace demvof::dem {

namespace {
PairConstants make_constants(const Material& a, const Material& b, const Interaction& in, RollingModel rm,
                             double rolling_damping) {
  PairConstants c;
  c.e_eff = effective_youngs(a, b);
  c.g_eff = effective_shear(a, b);
  c.gamma = damping_for_restitution(in.restitution);
  c.friction = in.friction;
  c.rolling = in.rolling_friction;
  c.rolling_model = rm;
  c.rolling_damping = rolling_damping;
  return c.with_derived();
}
inline Vec3 load(const std::vector<double>& a, std::size_t i) { return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }

// The batch kernel for the vector units this machine has (AVX-512, AVX2 with FMA, or
// the SSE2 of every x86-64), chosen when the program starts: one portable binary.
#define DEMVOF_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
template <RollingModel Model, bool OneType>
DEMVOF_VECTOR_CLONES double batch_of(PairBatch& b, const SphereState& s, double dt, double inv_dt) {
  return hertz_mindlin_batch<Model, OneType>(b, s, dt, inv_dt);
}
template <bool OneType>
double evaluate_batch_of(PairBatch& batch, const SphereState& s, double dt, double inv_dt, RollingModel model) {
  switch (model) {
    case RollingModel::none: return batch_of<RollingModel::none, OneType>(batch, s, dt, inv_dt);
    case RollingModel::cdt: return batch_of<RollingModel::cdt, OneType>(batch, s, dt, inv_dt);
    case RollingModel::epsd: return batch_of<RollingModel::epsd, OneType>(batch, s, dt, inv_dt);
  }
  return 0.0;
}
/// The batch's contacts; returns the largest overlap over the smaller diameter. With one
/// type, on AVX-512, the kernel in explicit vectors (contact_kernel_avx512.hpp).
double evaluate_batch(PairBatch& batch, const SphereState& s, double dt, double inv_dt, RollingModel model, bool one_type) {
  if (one_type && avx512_contact_kernel_built && has_avx512()) return hertz_mindlin_batch_avx512(batch, s, dt, inv_dt, model);
  return one_type ? evaluate_batch_of<true>(batch, s, dt, inv_dt, model) : evaluate_batch_of<false>(batch, s, dt, inv_dt, model);
}
template <RollingModel Model, bool OneType>
DEMVOF_VECTOR_CLONES void wall_batch_of(WallBatch& b, const SphereState& s, const PairConstants* c, double dt, double inv_dt) {
  hertz_mindlin_wall_batch<Model, OneType>(b, s, c, dt, inv_dt);
}
template <bool OneType>
void evaluate_wall_batch_of(WallBatch& b, const SphereState& s, const PairConstants* c, double dt, double inv_dt,
                            RollingModel model) {
  switch (model) {
    case RollingModel::none: return wall_batch_of<RollingModel::none, OneType>(b, s, c, dt, inv_dt);
    case RollingModel::cdt: return wall_batch_of<RollingModel::cdt, OneType>(b, s, c, dt, inv_dt);
    case RollingModel::epsd: return wall_batch_of<RollingModel::epsd, OneType>(b, s, c, dt, inv_dt);
  }
}
/// The wall batch's contacts; c: per sphere type, the constants with the walls.
void evaluate_wall_batch(WallBatch& b, const SphereState& s, const PairConstants* c, double dt, double inv_dt,
                         RollingModel model, bool one_type) {
  if (one_type) evaluate_wall_batch_of<true>(b, s, c, dt, inv_dt, model);
  else evaluate_wall_batch_of<false>(b, s, c, dt, inv_dt, model);
}
}  // namespace

[[gnu::always_inline]] inline void Engine::store_motion(std::size_t i, const double* dv_end, const double* dw_end) {
  double* m = &motion_[motion::kStride * i];
  for (std::size_t c = 0; c < 3; ++c) m[motion::kRecordDvEnd + c] = dv_end[c], m[motion::kRecordDwEnd + c] = dw_end[c];
  m[motion::kRecordMass] = p_.mass[i], m[motion::kRecordInertia] = p_.inertia[i];
}

Engine::Engine(EngineSettings s) : s_(s) {
  materials_ = s.types.empty() ? std::vector<Material>{s.particle} : s.types;
  const std::size_t nt = materials_.size();
  if (!s.types.empty() && (s.pair_interactions.size() != nt * nt || s.wall_interactions.size() != nt))
    throw std::invalid_argument("DEM types: need types^2 pair interactions and one wall interaction per type");
  for (std::size_t a = 0; a < nt; ++a) {
    for (std::size_t b = 0; b < nt; ++b) {
      const Interaction& in = s.types.empty() ? s.particle_particle : s.pair_interactions[a * nt + b];
      if (!s.types.empty() && !(in.restitution == s.pair_interactions[b * nt + a].restitution &&
                                in.friction == s.pair_interactions[b * nt + a].friction &&
                                in.rolling_friction == s.pair_interactions[b * nt + a].rolling_friction))
        throw std::invalid_argument("DEM types: the pair interactions must be symmetric");
      pp_.push_back(make_constants(materials_[a], materials_[b], in, s.rolling_model, s.rolling_damping));
    }
    pw_.push_back(make_constants(materials_[a], s.wall, s.types.empty() ? s.particle_wall : s.wall_interactions[a],
                                 s.rolling_model, s.rolling_damping));
  }
  list_.set_periodic(s.periodic);
  list_.set_history_stride(s.rolling_model == RollingModel::epsd ? kHistory : kTangentialHistory);
}

namespace {
// A sphere's mass and moment of inertia (the AVX-512 kernel computes them so too, in this
// order of operations, where they are these: Engine::find_mass_formula)
double mass_per_cubed_radius(double density) { return density * 4.0 / 3.0 * 3.14159265358979323846; }
double sphere_mass(double density, double radius) { return mass_per_cubed_radius(density) * radius * radius * radius; }
double sphere_inertia(double mass, double radius) { return 0.4 * mass * radius * radius; }
}  // namespace

std::size_t Engine::add(const Vec3& x, double radius, double id, double band, const Vec3& v, int type) {
  if (type < 0 || type >= type_count()) throw std::invalid_argument("DEM: particle type out of range");
  const double mass = sphere_mass(material(type).density, radius);
  const std::size_t slot = p_.append(x.data(), v.data(), radius, mass, sphere_inertia(mass, radius), id, band);
  p_.type[slot] = type;
  if (prepared_) {
    // added during the run (rain): no wall history yet; the list is rebuilt on the next
    // step (its position record no longer matches the particle count)
    for (auto& h : wall_history_) h.resize(kHistory * p_.size(), 0.0);
    if (basset_) basset_->resize(p_.size());
    p_.f[3 * slot + 2] = mass * s_.gravity[2];
    p_.f[3 * slot] = mass * s_.gravity[0];
    p_.f[3 * slot + 1] = mass * s_.gravity[1];
  }
  return slot;
}

void Engine::enable_basset(InverseSqrtKernel kernel) {
  basset_ = std::make_unique<BassetHistory>(std::move(kernel));
  basset_->resize(p_.size());
}

void Engine::add_wall(const Wall& w) {
  if (walls_.size() >= kMaxWalls) throw std::invalid_argument("at most 16 DEM walls (one contact bit each)");
  if (w.kind == Wall::Kind::distance_field && !w.field) throw std::invalid_argument("a distance-field wall needs its field");
  walls_.push_back(w);
  walls_.back().set_time(time_);
  if (prepared_) wall_history_.emplace_back(kHistory * p_.size(), 0.0);  // a wall added during the run
  wall_candidates_.clear();  // found again, with this wall, before the next forces
}

bool Engine::clear_of_walls(const Vec3& x, double r) const {
  for (const auto& w : walls_)
    if (wall_clearance(w, x) < r) return false;
  return true;
}

double Engine::rayleigh_time() const {
  double t = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p_.size(); ++i)
    t = std::min(t, dem::rayleigh_time(p_.radius[i], material(static_cast<int>(p_.type[i]))));
  return t;
}

void Engine::prepare(double dt) {
  double rmax = 0.0;
  for (double r : p_.radius) rmax = std::max(rmax, r);
  skin_ = s_.skin > 0.0 ? s_.skin : 0.5 * rmax;
  if (s_.periodic.any()) wrap_positions();
  wall_springs_live_ = false;  // the walls' springs start at zero
  wall_history_.assign(walls_.size(), std::vector<double>(kHistory * p_.size(), 0.0));
  if (basset_) basset_->resize(p_.size());
  rebuild();
  // the first forces: the spheres' motion as it is, no prediction of its change yet
  motion_.assign(motion::kStride * p_.size(), 0.0);
  const double none[3] = {0.0, 0.0, 0.0};
  for (std::size_t i = 0; i < p_.size(); ++i) store_motion(i, none, none);
  compute_forces(dt);
  prepared_ = true;
  forecast_.valid = false;  // a first kick before the force loop
}

void Engine::sync_near_springs() const {
  if (!near_springs_live_) return;
  const NeighborList::Rows rows = list_.rows();
  const auto stride = static_cast<std::size_t>(list_.history_stride());
  for (const NearRows& near : near_)
    for (std::size_t m = 0; m < near.size; ++m) {
      const std::size_t k = near.entry[m];
      std::copy_n(&near.springs[stride * m], stride, rows.history + stride * k);
      rows.holds[k] = near.holds[m];
    }
  near_springs_live_ = false;
}

template <class F>
void Engine::for_each_wall_spring(F&& f) const {
  for (std::size_t r = 0; r < wall_rows_.size(); ++r) {
    std::size_t s = wall_row_start_[r];
    for (std::uint32_t bits = wall_row_bits_[r]; bits != 0; bits &= bits - 1, ++s)
      f(static_cast<std::size_t>(__builtin_ctz(bits)), std::size_t{wall_rows_[r]}, s);
  }
}

void Engine::sync_wall_springs() const {
  if (!wall_springs_live_) return;
  for_each_wall_spring([&](std::size_t w, std::size_t i, std::size_t s) {
    std::copy_n(&wall_springs_[kHistory * s], kHistory, &wall_history_[w][kHistory * i]);
  });
  wall_springs_live_ = false;
}

void Engine::rebuild() {
  sync_near_springs();  // the build carries the list's history over
  sync_wall_springs();  // the slots are about to move
  const std::size_t n = p_.size();
  std::vector<std::size_t> previous(n);
  std::iota(previous.begin(), previous.end(), 0);
  if (list_.builds() == 0 || ++rebuilds_since_reorder_ >= s_.reorder_every) {
    // Reorder the arrays by linked cell: neighbours become neighbours in memory.
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    const auto perm = NeighborList::cell_order(p_, 2.0 * rmax + skin_, s_.periodic);
    p_.permute(perm);
    for (auto& h : wall_history_) permute_blocks(h, perm, kHistory);
    if (motion_.size() == motion::kStride * n) permute_blocks(motion_, perm, motion::kStride);
    if (basset_) basset_->permute(perm);
    wall_mask_.resize(n, 0);  // spheres added since the last force evaluation touch no wall yet
    permute_blocks(wall_mask_, perm, 1);
    previous = perm;
    rebuilds_since_reorder_ = 0;
  }
  list_.build(p_, skin_, previous);
  find_mass_formula();
  find_list_degree();
  skin_drift_ = 0.0;    // every sphere at its build position
  near_valid_ = false;  // made anew from the new list
  find_wall_candidates();
  estimate_row_work();
}

std::size_t Engine::chunk_start(int t, int nthreads) const {
  const std::size_t n = p_.size();
  if (t >= nthreads) return n;
  if (row_work_.size() != n + 1) return std::min(n, (n + nthreads - 1) / nthreads * static_cast<std::size_t>(t));
  const double share = row_work_[n] * t / nthreads;
  // the first row whose work before it reaches the share
  return static_cast<std::size_t>(std::lower_bound(row_work_.begin(), row_work_.end() - 1, share) - row_work_.begin());
}

void Engine::find_early_slots(const std::vector<std::size_t>& bounds) {
  const std::size_t chunks = bounds.size() - 1;
  early_.assign(chunks, {});
  for (std::size_t c = 0; c + 1 < chunks; ++c)
    for (std::size_t i = bounds[c]; i < bounds[c + 1]; ++i)
      for (std::size_t k = list_.begin(i); k < list_.end(i); ++k) {
        const std::size_t j = list_.neighbor(k);
        if (j < bounds[c + 1]) continue;  // this chunk's
        const auto owner = static_cast<std::size_t>(std::upper_bound(bounds.begin(), bounds.end(), j) - bounds.begin()) - 1;
        early_[owner].push_back(j);
      }
  for (auto& e : early_) {
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
  }
}

void Engine::find_list_degree() {
  // the most partners a sphere has in the list: its row and the rows it is in
  const std::size_t n = p_.size();
  max_list_degree_ = 0;
  if (!list_.built_for(p_)) return;  // (no fused kicks then)
  const NeighborList::Rows rows = list_.rows();
  std::vector<std::uint32_t> degree(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    degree[i] += static_cast<std::uint32_t>(rows.offsets[i + 1] - rows.offsets[i]);
    for (std::size_t k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k) ++degree[rows.neighbors[k]];
  }
  max_list_degree_ = n ? *std::max_element(degree.begin(), degree.end()) : 0;
}

void Engine::find_mass_formula() {
  mass_per_cubed_radius_ = 0.0, uniform_radius_ = 0.0, masses_unchecked_ = false;
  if (type_count() != 1) return;
  const double c = mass_per_cubed_radius(materials_[0].density);
  bool uniform = p_.size() > 0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double r = p_.radius[i], m = sphere_mass(materials_[0].density, r);
    if (p_.mass[i] != m || p_.inertia[i] != sphere_inertia(m, r)) return;
    uniform = uniform && r == p_.radius[0];
  }
  mass_per_cubed_radius_ = c;
  if (uniform) uniform_radius_ = p_.radius[0];
}

void Engine::estimate_row_work() {
  // Per row: 2 for its set-up and walls, 1 per listed pair (the distance test) and 3 more
  // per pair in contact at the build (the kernel and the scatter), as the 1-thread
  // profile of a bed shares them out. Contacts are not spread evenly over the slots (a
  // bed's floor is denser than its surface), and equal numbers of spheres per thread
  // left one thread waiting at the barrier for 7-12 % of a 2-thread bed's time. From the
  // build positions, which checkpoints keep, so that a restart splits the same way and
  // its sums stay bit-identical.
  const std::size_t n = p_.size();
  const std::vector<double>& xb = list_.positions_at_build();
  early_threads_ = 0;  // the chunks move with the work
  row_work_.clear();
  if (xb.size() != 3 * n) return;
  row_work_.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    double work = 2.0;
    for (std::size_t k = list_.begin(i); k < list_.end(i); ++k) {
      const std::size_t j = list_.neighbor(k);
      double r[3] = {xb[3 * i] - xb[3 * j], xb[3 * i + 1] - xb[3 * j + 1], xb[3 * i + 2] - xb[3 * j + 2]};
      s_.periodic.nearest_image(r);
      const double rs = p_.radius[i] + p_.radius[j];
      work += r[0] * r[0] + r[1] * r[1] + r[2] * r[2] < rs * rs ? 4.0 : 1.0;
    }
    row_work_[i + 1] = row_work_[i] + work;
  }
}

void Engine::find_wall_candidates() {
  // Until the next rebuild no sphere moves more than half the skin from where it stood
  // at this build (NeighborList::moved_beyond_half_skin), and the gap to a plane or to the
  // vessel cylinder changes at most by the distance moved: a wall farther than
  // r + skin/2 now cannot be touched before then. Such a wall is skipped in the force
  // loop; the turning distance fields and the head (cut off at its join, so the gap
  // jumps there) are checked for every sphere and step.
  sync_wall_springs();  // by the rows about to be replaced
  const std::size_t n = p_.size(), nw = walls_.size();
  const std::vector<double>& xb = list_.positions_at_build();
  wall_candidates_.assign(n, 0);
  // the force loop's walls visit only the spheres with a candidate or a contact, and
  // their springs come along in its order
  const auto list_rows = [&] {
    wall_rows_.clear(), wall_row_bits_.clear(), wall_row_start_.assign(1, 0);
    max_candidate_walls_ = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t bits = wall_candidates_[i] | (i < wall_mask_.size() ? wall_mask_[i] : 0u);
      if (bits == 0) continue;
      const auto walls = static_cast<std::uint32_t>(__builtin_popcount(bits));
      wall_rows_.push_back(static_cast<std::uint32_t>(i));
      wall_row_bits_.push_back(bits);
      wall_row_start_.push_back(wall_row_start_.back() + walls);
      max_candidate_walls_ = std::max<std::size_t>(max_candidate_walls_, walls);
    }
    wall_springs_.resize(kHistory * std::size_t{wall_row_start_.back()});
    for_each_wall_spring([&](std::size_t w, std::size_t i, std::size_t s) {
      std::copy_n(&wall_history_[w][kHistory * i], kHistory, &wall_springs_[kHistory * s]);
    });
    wall_springs_live_ = true;
  };
  if (xb.size() != 3 * n) {  // not built for these particles: every wall, every sphere
    wall_candidates_.assign(n, static_cast<std::uint16_t>((1u << nw) - 1u));
    list_rows();
    return;
  }
  std::uint32_t always = 0;
  std::vector<std::size_t> screened;
  for (std::size_t w = 0; w < nw; ++w) {
    const Wall& wl = walls_[w];
    const bool plane = wl.kind == Wall::Kind::plane, cylinder = wl.kind == Wall::Kind::cylinder;
    // a wrap through a periodic side moves the sphere a period: only a gap that does not
    // change along the periodic axes (a plane's normal across them, the cylinder's axis
    // along them) may be screened
    bool across_periodic = false;
    for (int a = 0; a < 3; ++a)
      if (s_.periodic.on[a] && (plane ? wl.normal[a] != 0.0 : a != 2)) across_periodic = true;
    if ((plane || cylinder) && !across_periodic) screened.push_back(w);
    else always |= 1u << w;
  }
  const double margin = 0.5 * skin_ * (1.0 + 1e-9);  // and the rounding of the two gaps
  const long nl = static_cast<long>(n);
#pragma omp parallel for schedule(static) if (nl >= kParallelParticles)
  for (long ii = 0; ii < nl; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 x(xb[3 * i], xb[3 * i + 1], xb[3 * i + 2]);
    std::uint32_t bits = always;
    for (std::size_t w : screened) {
      const Wall& wl = walls_[w];
      double gap;
      if (wl.kind == Wall::Kind::plane) {
        gap = (x - wl.point).dot(wl.normal);
      } else {  // the whole cylinder's gap, its lower cut-off z_min ignored
        const double dx = x[0] - wl.point[0], dy = x[1] - wl.point[1];
        gap = wl.radius - std::sqrt(dx * dx + dy * dy);
      }
      if (gap < p_.radius[i] + margin) bits |= 1u << w;
    }
    wall_candidates_[i] = static_cast<std::uint16_t>(bits);
  }
  list_rows();
}

void Engine::set_time(double t) {
  time_ = t;
  for (auto& w : walls_) w.set_time(t);
}

void Engine::compute_forces(double dt, bool drift, bool both) {
  const long n = static_cast<long>(p_.size());
  const std::size_t nw = walls_.size();
  if (wall_mask_.size() != p_.size()) wall_mask_.resize(p_.size(), 0);
  if (wall_candidates_.size() != p_.size()) find_wall_candidates();
  if (masses_unchecked_) find_mass_formula();  // (the particle arrays were open for writing)
  for (auto& w : walls_) w.set_time(time_);  // turning walls stand where they are at this time
  p_.f.resize(3 * p_.size());
  p_.t.resize(3 * p_.size());
  const double inv_dt = 1.0 / dt;
  const bool epsd = s_.rolling_model == RollingModel::epsd;  // the list keeps a rolling spring
  const auto history_stride = static_cast<std::size_t>(list_.history_stride());
  long contacts = 0, wall_contacts = 0;
  // the near lists: read them, or make them anew in this pass (the first time, after a
  // rebuild, or once a sphere may have closed half the margin; 32-bit entries)
  const bool near_on = s_.near_lists && list_.entries() < (std::size_t{1} << 32) && p_.size() < (std::size_t{1} << 32);
  const double near_margin = this->near_margin();
  const bool near_expired = !near_valid_ || 2.0 * near_drift_ > 0.9 * near_margin;
  double max_overlap = 0.0;
  const bool periodic = s_.periodic.any();
  const auto nt_types = static_cast<std::size_t>(type_count());
  // Each contact is evaluated once (half list). A thread owns a contiguous chunk of
  // slots and writes forces straight into the particle arrays for the slots of its
  // chunk; a reaction on a partner in another chunk (rare after cell reordering) goes to
  // a per-thread spill list, applied after the loop by the owner in thread order: no
  // atomics, and the same sums for the same thread count (restarts on the same threads
  // are bit-identical).
  // With the first half kick in the loop: the slots each chunk must move before it (the
  // rows of lower chunks read them), found once for a list and the team foreseen.
  const int team = n >= kParallelParticles ? omp_get_max_threads() : 1;
  if (drift && early_threads_ != team) {
    std::vector<std::size_t> bounds;
    for (int t = 0; t <= team; ++t) bounds.push_back(chunk_start(t, team));
    find_early_slots(bounds);
    early_threads_ = team;
  }
  double force2 = 0.0, drift_v2 = 0.0;  // the largest contact force squared; drift speed squared
#pragma omp parallel reduction(+ : contacts, wall_contacts) reduction(max : max_overlap, force2, drift_v2) if (n >= kParallelParticles)
  {
    const int nthreads = omp_get_num_threads(), tid = omp_get_thread_num();
    // This thread's chunk: equal shares of the estimated work (estimate_row_work), not
    // equal numbers of spheres. The split depends only on the list and its build
    // positions, so the sums stay the same for the same thread count.
    const NeighborList::Rows rows = list_.rows();
    const auto un = static_cast<std::size_t>(n);
    const auto boundary = [&](int t) { return chunk_start(t, nthreads); };
    const std::size_t lo = boundary(tid), hi = boundary(tid + 1);
    // The step's first half kick ahead of this chunk's rows (DriftAhead). The slots of
    // this chunk that rows of the chunks below read (early_) move now, before the barrier
    // that ends the single below.
    DriftAhead ahead;
    if (drift) {
      ahead.kick = kick_arrays();
      ahead.half_dt = 0.5 * dt, ahead.dt = dt, ahead.wrap = s_.periodic.any(), ahead.box = s_.periodic;
      ahead.part = both ? KickPart::both : KickPart::first;
      if (early_threads_ == nthreads) {
        ahead.begin(early_[static_cast<std::size_t>(tid)], lo, hi);
      } else {  // (a team other than foreseen: the whole chunk now)
        ahead.move(lo, hi);
      }
    }
#pragma omp single
    {
      spills_.resize(static_cast<std::size_t>(nthreads));  // emptied, their room kept: no allocations a step
      for (auto& sp : spills_) sp.clear();
      thread_loads_.assign(static_cast<std::size_t>(nthreads) * nw, WallLoad{});
      // the near lists are made anew by every thread or none (each makes its own chunk's)
      bool chunks_moved = near_.size() != static_cast<std::size_t>(nthreads);
      for (int t = 0; t < nthreads && !chunks_moved; ++t)
        chunks_moved = near_[static_cast<std::size_t>(t)].lo != boundary(t) || near_[static_cast<std::size_t>(t)].hi != boundary(t + 1);
      near_refresh_ = near_on && (near_expired || chunks_moved);
      // a pass that reads the list's rows reads their springs there (and a thread count
      // that changed drops near lists)
      if (!near_on || near_refresh_) sync_near_springs();
      if (near_on) near_.resize(static_cast<std::size_t>(nthreads));
    }
    auto& spill = spills_[static_cast<std::size_t>(tid)];
    WallLoad* loads = thread_loads_.data() + static_cast<std::size_t>(tid) * nw;
    PairBatch batch{};  // zeroed: carry_over copies whole vectors, past the contacts too
    // The arrays as raw pointers private to the thread (in registers, not reloaded
    // through the shared particle arrays after each store).
    const double* const x = p_.x.data();
    const double* const radius = p_.radius.data();
    const double* const type = p_.type.data();
    double* const force = p_.f.data();
    double* const torque = p_.t.data();
    const Vec3 gravity = s_.gravity;
    const RollingModel rolling_model = s_.rolling_model;
    const PeriodicBox box = s_.periodic;
    // this chunk's near list: made in this pass from the whole rows, or read
    NearRows no_near;
    NearRows& near = near_on ? near_[static_cast<std::size_t>(tid)] : no_near;
    const bool make_near = near_on && near_refresh_;
    const bool read_near = near_on && !make_near;
    if (make_near) {
      near.lo = lo, near.hi = hi;
      const std::size_t listed = rows.offsets[hi] - rows.offsets[lo];
      near.partner.resize(listed), near.slot.resize(listed), near.entry.resize(listed);
    }
    std::uint32_t* const near_partners = near.partner.data();
    std::uint32_t* const near_entries = near.entry.data();
    std::uint32_t* const near_slots = near.slot.data();
    std::size_t near_end = 0;  // the pairs so far, in the loop's order
    // where the pairs' springs and flags are: read from the near list, at the pair's
    // place in it (in the loop's order), else at its list entry. A pass that reads the
    // near list walks it as one stream (walk_near_pairs); the others walk the list's
    // whole rows here.
    double* const springs = read_near ? near.springs.data() : rows.history;
    unsigned char* const holds = read_near ? near.holds.data() : rows.holds;
    // where the batch kernels read the spheres and the pair constants
    SphereState state;
    state.v = p_.v.data(), state.w = p_.w.data(), state.motion = motion_.data();
    state.mass_per_cubed_radius = mass_per_cubed_radius_, state.uniform_radius = uniform_radius_;
    state.constants = pp_.data();
    // evaluate the gathered contacts and scatter their forces: onto i (this chunk's) and
    // the partner j, directly in this chunk, else through the spill list
    // (the kernel gives both torques and the largest overlap; the contact counts come
    // from the list's flags when they are asked for, contact_counts)
    // (the first `lanes` contacts: kSize of them, or all that are left at the end; the
    // rest stays in the batch, in order)
    const auto flush = [&](int lanes) {
      const int total = batch.count;
      batch.count = lanes;
      max_overlap = std::max(max_overlap, evaluate_batch(batch, state, dt, inv_dt, rolling_model, nt_types == 1));
      force2 = std::max(force2, batch.force2_max);
      // (the arrays and bounds as locals: captured by reference, they were reloaded after
      // every store through a double*)
      double* const fs = force;
      double* const ts = torque;
      double* const hs = springs;
      const std::size_t stride = history_stride, own_end = hi;
      for (int q = 0; q < lanes; ++q) {
        const std::size_t i = batch.slot_i[q], j = batch.slot_j[q];
        const double f[3] = {batch.fx[q], batch.fy[q], batch.fz[q]};
        const double ti[3] = {batch.tix[q], batch.tiy[q], batch.tiz[q]}, tj[3] = {batch.tjx[q], batch.tjy[q], batch.tjz[q]};
        for (int e = 0; e < 3; ++e) fs[3 * i + e] += f[e], ts[3 * i + e] += ti[e];
        if (j < own_end) {
          for (int e = 0; e < 3; ++e) fs[3 * j + e] -= f[e], ts[3 * j + e] += tj[e];
        } else {
          spill.push_back({j, Vec3(-f[0], -f[1], -f[2]), Vec3(tj[0], tj[1], tj[2])});
        }
        double* h = hs + stride * batch.entry[q];
        h[0] = batch.hx[q], h[1] = batch.hy[q], h[2] = batch.hz[q];
        if (epsd) h[3] = batch.mrx[q], h[4] = batch.mry[q], h[5] = batch.mrz[q];
      }
      contacts += lanes;
      batch.carry_over(lanes, total);
    };
    // the wall batch: its contacts evaluated, their forces added to the spheres (all in
    // this chunk) and their reactions, with the moment about the wall's point, to the
    // walls' loads (a turning wall's load is the particles' load on an impeller)
    WallBatch walls;
    const auto flush_walls = [&] {
      if (walls.count == 0) return;
      evaluate_wall_batch(walls, state, pw_.data(), dt, inv_dt, rolling_model, nt_types == 1);
      force2 = std::max(force2, walls.force2_max);
      // (the walls' loads in plain doubles: as Eigen vectors their sums went through
      // the stack, two values stored apart and loaded as one, which the store buffer
      // cannot forward; the same operations in the same order)
      // The load of the wall of the last contacts is summed in registers while the
      // contacts stay on it (most do: the floor's spheres come in a run): through memory,
      // each sum waited for the store of the one before. The same sums in the same order.
      double* const fs = force;
      double* const ts = torque;
      int current = -1;
      double load_f[3] = {0.0, 0.0, 0.0}, load_t[3] = {0.0, 0.0, 0.0};
      const auto keep_load = [&] __attribute__((always_inline)) {
        if (current < 0) return;
        WallLoad& l = loads[current];
        for (int e = 0; e < 3; ++e) l.force[e] = load_f[e], l.torque[e] = load_t[e];
      };
      for (int q = 0; q < walls.count; ++q) {
        const std::size_t i = walls.slot[q];
        const double f[3] = {walls.fx[q], walls.fy[q], walls.fz[q]};
        fs[3 * i] += f[0], fs[3 * i + 1] += f[1], fs[3 * i + 2] += f[2];
        ts[3 * i] += walls.tx[q], ts[3 * i + 1] += walls.ty[q], ts[3 * i + 2] += walls.tz[q];
        double* h = walls.springs[q];
        h[0] = walls.hx[q], h[1] = walls.hy[q], h[2] = walls.hz[q];
        if (epsd) h[3] = walls.mrx[q], h[4] = walls.mry[q], h[5] = walls.mrz[q];
        if (walls.wall[q] != current) {
          keep_load();
          current = walls.wall[q];
          const WallLoad& l = loads[current];
          for (int e = 0; e < 3; ++e) load_f[e] = l.force[e], load_t[e] = l.torque[e];
        }
        const double arm[3] = {walls.armx[q], walls.army[q], walls.armz[q]};
        // the moment arm x f, component by component as Eigen's cross
        const double moment[3] = {arm[1] * f[2] - arm[2] * f[1], arm[2] * f[0] - arm[0] * f[2], arm[0] * f[1] - arm[1] * f[0]};
        const double roll[3] = {walls.rollx[q], walls.rolly[q], walls.rollz[q]};
        for (int e = 0; e < 3; ++e) load_f[e] -= f[e], load_t[e] -= moment[e] + roll[e];
      }
      keep_load();
      walls.count = 0;
    };
    // The rows run downwards, each starting its sphere's sums (gravity) before anything
    // adds to them: a pair's reaction goes to its higher slot (half list), whose row has
    // then already started, and a lower row's reaction comes after. So no pass of its own
    // clears the forces first.
    std::size_t lost[PairBatch::kSize];
    // The list is read row after row downwards but each row upwards: the hardware's
    // prefetchers lose the stream, and the loads of the neighbour indices and springs
    // waited for memory. So the loop asks for the start of the list's arrays kListAhead
    // rows ahead (a line of indices, two of springs: a bed's row averages 4.7 entries,
    // 38 and 112 bytes, and the rows between are asked for in their turn; no loop, so
    // that the short rows of a dilute phase pay little). Fetching the partners' state
    // too gained nothing. The helpers are inlined at once: as functions of their own GCC
    // finds them free of side effects and drops their calls.
    constexpr std::size_t kListAhead = 16;
    // not where most rows are empty (a dilute phase), which only pays for the prefetches
    const bool fetch_ahead = rows.offsets[un] > un;
    const auto prefetch_list = [&](std::size_t row) __attribute__((always_inline)) {
      const std::size_t b = rows.offsets[row];
      __builtin_prefetch(rows.neighbors + b);
      __builtin_prefetch(rows.history + history_stride * b, 1);
      __builtin_prefetch(rows.history + history_stride * b + 8, 1);
      __builtin_prefetch(rows.holds + b, 1);
    };
    // what the walk over the near list reads and writes; its start_row starts a row's
    // sums in both walks (the mass from the motion record, whose line the kernel reads)
    NearWalk walk;
    walk.partner = near_partners, walk.slot = near_slots, walk.size = read_near ? near.size : 0;
    walk.springs = springs, walk.holds = holds, walk.stride = history_stride;
    walk.x = x, walk.radius = radius, walk.type = type, walk.types = nt_types, walk.motion = state.motion;
    walk.uniform_radius = uniform_radius_;
    walk.periodic = periodic, walk.box = box;
    walk.force = force, walk.torque = torque;
    for (int e = 0; e < 3; ++e) walk.gravity[e] = gravity[e];
    walk.drift = drift ? &ahead : nullptr;
    if (read_near) {
      std::size_t next_row = hi;
      for (std::size_t m = 0; m < walk.size;) {
        m = walk_near_pairs(walk, m, next_row, batch);
        if (batch.count >= PairBatch::kSize) flush(PairBatch::kSize);
      }
      walk.reach(lo);
      while (next_row > lo) walk.start_row(--next_row);  // the rows below the last near pair
    }
    // the whole rows, downwards (none in a pass that read the near list above)
    for (std::size_t i = read_near ? lo : hi; i-- > lo;) {
      if (fetch_ahead && i >= lo + kListAhead) prefetch_list(i - kListAhead);
      walk.reach(i);
      walk.start_row(i);
      const Vec3 xi = load(p_.x, i);
      const double ri = radius[i];
      const auto ti = nt_types == 1 ? std::size_t{0} : static_cast<std::size_t>(type[i]);  // one type: not read
      const std::size_t pair_row = ti * nt_types;
      // The row in pieces of up to kSize pairs (one piece but for a sphere with more than
      // kSize neighbours), without branches: every entry is written at the batch's next
      // lane, which only a touching pair keeps (a branch on contact or not, about even in
      // a bed, was mispredicted about every other pair). The batch kernel reads the rest.
      // Once the batch holds kSize contacts, those are evaluated and the rest carried
      // over (it had fewer than kSize before the piece: at most 2 kSize - 1 after).
      for (std::size_t k0 = rows.offsets[i], k1 = rows.offsets[i + 1]; k0 < k1; k0 += PairBatch::kSize) {
        const std::size_t k_end = std::min(k1, k0 + PairBatch::kSize);
        int q = batch.count, n_lost = 0;
        for (std::size_t k = k0; k < k_end; ++k) {
          const std::size_t j = rows.neighbors[k];
          double r[3] = {xi[0] - x[3 * j], xi[1] - x[3 * j + 1], xi[2] - x[3 * j + 2]};
          if (periodic) box.nearest_image(r);
          const double rj = radius[j], rs = ri + rj;
          const double d2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
          const bool touching = d2 < rs * rs;
          batch.put(q, r, ri, rj, i, j, k, springs + history_stride * k, epsd,
                    nt_types == 1 ? 0 : pair_row + static_cast<std::size_t>(type[j]));
          track_contact(holds, k, touching, lost, n_lost);
          q += touching;
          if (make_near) {  // a pair that may touch before the near list expires
            near_entries[near_end] = static_cast<std::uint32_t>(k);
            near_partners[near_end] = static_cast<std::uint32_t>(j);
            near_slots[near_end] = static_cast<std::uint32_t>(i);
            near_end += d2 < (rs + near_margin) * (rs + near_margin);
          }
        }
        for (int e = 0; e < n_lost; ++e) {
          double* h = springs + history_stride * lost[e];
          std::fill(h, h + history_stride, 0.0);
        }
        batch.count = q;
        if (q >= PairBatch::kSize) flush(PairBatch::kSize);
      }
    }
    flush(batch.count);  // the last contacts of the chunk
    // The walls, after the pairs and upwards (their springs, in wall_springs_, are kept
    // in this order), for the spheres that may touch one (find_wall_candidates lists
    // them): each contact's geometry here, its forces in the wall batch (flush_walls). Not in the rows above: the spheres' sums
    // then take the walls' share at a point that depends on when the pairs' batch
    // filled, which differs with and without the near lists.
    // (a wall row's walls are those it had at find_wall_candidates: its contacts since
    // are among them, and a contact lost since is checked in vain)
    const auto first_row = std::lower_bound(wall_rows_.begin(), wall_rows_.end(), lo);
    const auto r_lo = static_cast<std::size_t>(first_row - wall_rows_.begin());
    const auto r_hi = static_cast<std::size_t>(std::lower_bound(first_row, wall_rows_.end(), hi) - wall_rows_.begin());
    // (the wall rows' spheres lie apart in the arrays: their positions and what the wall
    // kernel reads of them are asked for some rows ahead)
    constexpr std::size_t kWallRowsAhead = 12;
    for (std::size_t r = r_lo; r < r_hi; ++r) {
      if (r + kWallRowsAhead < r_hi) {
        const std::size_t ahead_slot = wall_rows_[r + kWallRowsAhead];
        __builtin_prefetch(x + 3 * ahead_slot);
        __builtin_prefetch(state.motion + motion::kStride * ahead_slot);
        __builtin_prefetch(state.v + 3 * ahead_slot);
        __builtin_prefetch(state.w + 3 * ahead_slot);
        __builtin_prefetch(radius + ahead_slot);
        __builtin_prefetch(wall_mask_.data() + ahead_slot);
      }
      const std::size_t i = wall_rows_[r];
      std::uint32_t mask = wall_mask_[i];
      const std::uint32_t wall_bits = wall_row_bits_[r];
      double* h = &wall_springs_[kHistory * std::size_t{wall_row_start_[r]}];  // its first wall's springs
      const Vec3 xi = load(p_.x, i);
      const double ri = radius[i];
      const auto ti = nt_types == 1 ? std::size_t{0} : static_cast<std::size_t>(type[i]);
      if (walls.count + (wall_row_start_[r + 1] - wall_row_start_[r]) > WallBatch::kSize) flush_walls();  // (its walls' count)
      for (std::uint32_t unchecked = wall_bits; unchecked != 0; unchecked &= unchecked - 1, h += kHistory) {
        const auto wl = static_cast<std::size_t>(__builtin_ctz(unchecked));  // the lowest wall left
        const std::uint32_t bit = 1u << wl;
        WallContact wc;
        const Wall& wall = walls_[wl];
        const bool within = wall.kind == Wall::Kind::plane ? plane_contact(wall, xi, ri, wc) : wall_contact(wall, xi, ri, wc);
        if (!within || wc.gap >= ri) {
          if (mask & bit) {  // contact lost since the last step: the springs relax
            std::fill(h, h + kHistory, 0.0);
            mask &= ~bit;
          }
          continue;
        }
        mask |= bit;
        const double overlap = ri - wc.gap;
        const int q = walls.count++;
        walls.nx[q] = wc.normal[0], walls.ny[q] = wc.normal[1], walls.nz[q] = wc.normal[2];
        walls.overlap[q] = overlap, walls.radius[q] = ri;
        walls.ux[q] = wc.velocity[0], walls.uy[q] = wc.velocity[1], walls.uz[q] = wc.velocity[2];
        walls.slot[q] = i, walls.type[q] = ti, walls.wall[q] = static_cast<int>(wl), walls.springs[q] = h;
        walls.hx[q] = h[0], walls.hy[q] = h[1], walls.hz[q] = h[2], walls.mrx[q] = h[3], walls.mry[q] = h[4], walls.mrz[q] = h[5];
        const Vec3 arm = xi - wc.gap * wc.normal - wall.point;
        walls.armx[q] = arm[0], walls.army[q] = arm[1], walls.armz[q] = arm[2];
        ++wall_contacts;
        if (overlap > max_overlap * 2.0 * ri) max_overlap = overlap / (2.0 * ri);
      }
      wall_mask_[i] = static_cast<std::uint16_t>(mask);
    }
    flush_walls();
    drift_v2 = ahead.v2_max;
    if (make_near) {  // the near pairs take their springs and flags along
      near.size = near_end;
      near.springs.resize(history_stride * near_end);
      near.holds.resize(near_end);
      for (std::size_t m = 0; m < near_end; ++m) {
        const std::size_t k = near_entries[m];
        std::copy_n(rows.history + history_stride * k, history_stride, &near.springs[history_stride * m]);
        near.holds[m] = rows.holds[k];
      }
    }
#pragma omp barrier
    // spilled reactions onto this thread's chunk, from every thread in thread order
    for (const auto& sp : spills_)
      for (const auto& e : sp)
        if (e.slot >= lo && e.slot < hi) {
          for (int q = 0; q < 3; ++q) p_.f[3 * e.slot + q] += e.force[q], p_.t[3 * e.slot + q] += e.torque[q];
        }
  }
  wall_loads_.assign(nw, WallLoad{});
  for (std::size_t k = 0; k < thread_loads_.size(); ++k) {  // in thread order: reproducible sums
    wall_loads_[k % nw].force += thread_loads_[k].force;
    wall_loads_[k % nw].torque += thread_loads_[k].torque;
  }
  stats_.contacts = contacts;
  stats_.wall_contacts = wall_contacts;
  stats_.max_overlap = max_overlap;
  force2_max_ = force2, loop_v2_max_ = drift_v2;
  // the loop's copies of the springs are now the live ones (newer than the list's and the
  // per-slot wall history, even where a reader had them written back since they were made)
  near_springs_live_ = near_on;
  wall_springs_live_ = true;
  if (near_on && near_refresh_) {
    near_valid_ = true;
    near_drift_ = 0.0;
    ++near_builds_;
  }
  if (!near_on) near_valid_ = false;
}

template <bool Drift>
bool Engine::kick(double half_dt, double dt) {
  const long n = static_cast<long>(p_.size());
  // with the drift, whether some sphere left half the skin (checked here rather than in a
  // pass of its own over the positions)
  const bool listed = list_.built_for(p_);
  int moved = 0;
  double v2_max = 0.0;  // with the drift, the largest speed squared (the near lists' drift)
  if constexpr (Drift) motion_.resize(motion::kStride * p_.size());  // spheres may have been added
  if (fluid_coupled_) {
    BassetHistory* basset = basset_.get();
    if (basset) basset->begin_step(dt);
#pragma omp parallel for schedule(static) reduction(| : moved) reduction(max : v2_max) if (n >= kParallelParticles)
    for (long ii = 0; ii < n; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const std::size_t b = 3 * i;
      // the Basset history: an explicit force from the earlier steps and the last
      // interval's added mass 2 K sqrt(dt), like the virtual mass taken implicitly
      const double kb = basset ? p_.basset_coefficient[i] : 0.0;
      if (basset) {
        if constexpr (Drift) basset->start(i, kb, &p_.v[b], &p_.fluid_velocity[b]);
      }
      const double* fb = basset ? basset->explicit_force(i) : nullptr;
      // the fluid the sphere must accelerate with it (virtual mass) adds to its inertia in
      // translation: (m + m_a) dv/dt = F + F_fluid + beta (u_f - v)
      const double mb = basset ? basset->implicit_mass(kb) : 0.0;
      const double im = half_dt / (p_.mass[i] + p_.added_mass[i] + mb), iI = half_dt / p_.inertia[i];
      const double relax = 1.0 / (1.0 + im * p_.drag_beta[i]);
      // the fluid's rotational drag, implicit like the drag: I dw/dt = T + b_r (spin_f - w)
      const double spin_relax = 1.0 / (1.0 + iI * p_.rotation_beta[i]);
      // the lifts depend on this sub-step's v and w, so they are evaluated here (explicit
      // over a DEM sub-step, far below their time scales m / (c |w|))
      double lift[3] = {0.0, 0.0, 0.0};
      const double cm = p_.magnus_coefficient[i], cs = p_.saffman_coefficient[i];
      if (cm != 0.0 || cs != 0.0) {
        const Vec3 ur(p_.fluid_velocity[b] - p_.v[b], p_.fluid_velocity[b + 1] - p_.v[b + 1], p_.fluid_velocity[b + 2] - p_.v[b + 2]);
        const Vec3 spin(p_.fluid_spin[b], p_.fluid_spin[b + 1], p_.fluid_spin[b + 2]);
        const Vec3 wr = load(p_.w, i) - spin;
        // Magnus: c_M (u_f - v) x (w - curl/2); Saffman: c_S (u_f - v) x curl, curl = 2 spin
        const Vec3 f = ur.cross(cm * wr + 2.0 * cs * spin);
        lift[0] = f[0], lift[1] = f[1], lift[2] = f[2];
      }
      // the contact dashpots' end-of-step prediction (compute_forces): half a step of
      // the last contact forces alone, as without the fluid
      double dv_end[3], dw_end[3];
      if constexpr (Drift) {
        const double ip = half_dt / p_.mass[i];
        for (std::size_t c = 0; c < 3; ++c) dv_end[c] = ip * p_.f[b + c], dw_end[c] = iI * p_.t[b + c];
      }
      for (std::size_t c = b; c < b + 3; ++c) {
        const double uf = p_.fluid_velocity[c];
        const double fh = fb ? fb[c - b] : 0.0;
        p_.v[c] = (p_.v[c] + im * (p_.f[c] + p_.fluid_force[c] + fh + lift[c - b] + p_.drag_beta[i] * uf)) * relax;
        p_.w[c] = (p_.w[c] + iI * (p_.t[c] + p_.rotation_beta[i] * p_.fluid_spin[c])) * spin_relax;
        if constexpr (Drift) p_.x[c] += dt * p_.v[c];
      }
      if constexpr (Drift) {
        v2_max = std::max(v2_max, p_.v[b] * p_.v[b] + p_.v[b + 1] * p_.v[b + 1] + p_.v[b + 2] * p_.v[b + 2]);
        store_motion(i, dv_end, dw_end);
        if (listed) moved |= list_.moved_beyond_half_skin(&p_.x[b], i) ? 1 : 0;
      } else {
        if (basset) basset->finish(i, kb, &p_.v[b], &p_.fluid_velocity[b], &p_.history_impulse[b]);
      }
    }
    if constexpr (Drift) near_drift_ += dt * std::sqrt(v2_max), drift_v2_max_ = v2_max;  // the largest step of a sphere
    skin_drift_ = std::numeric_limits<double>::infinity();  // (not followed with a fluid)
    return Drift && (!listed || moved != 0);
  }
  // without a fluid; the second forecasts the next step's first where that can run in
  // the force loop (then listed, no fluid)
  const bool forecast = !Drift && s_.drift_in_force_loop && listed;
  const DriftSums sums = kick_spheres(half_dt, dt, Drift ? KickPart::first : forecast ? KickPart::second_forecast : KickPart::second);
  if constexpr (Drift) {
    // the largest distance from the build, as checked (rounded up)
    if (listed) skin_drift_ = skin_drift_after(0.0, std::sqrt(sums.r2_max));
  } else if (forecast) {
    // The next drift's bound: this one plus its largest step. Below half the skin with
    // room for the rounding, the check the first half kick makes (r2 > (skin / 2)^2 for
    // some sphere) cannot hold: the next step may skip it and kick in its force loop.
    const double bound = skin_drift_after(skin_drift_, dt * std::sqrt(sums.v2_max));
    forecast_ = {bound < 0.5 * list_.skin() * (1.0 - 1e-6), dt, p_.size(), sums.v2_max, bound};
  }
  moved = sums.moved ? 1 : 0, v2_max = sums.v2_max;
  if constexpr (Drift) near_drift_ += dt * std::sqrt(v2_max), drift_v2_max_ = v2_max;  // the largest step of a sphere
  return Drift && (!listed || moved != 0);
}

HalfKick Engine::kick_arrays() {
  HalfKick k;
  k.x = p_.x.data(), k.v = p_.v.data(), k.w = p_.w.data(), k.f = p_.f.data(), k.t = p_.t.data();
  k.mass = p_.mass.data(), k.inertia = p_.inertia.data(), k.motion = motion_.data();
  if (uniform_radius_ != 0.0) k.uniform_mass = p_.mass[0], k.uniform_inertia = p_.inertia[0];  // (all the same)
  return k;
}

DriftSums Engine::kick_spheres(double half_dt, double dt, KickPart part) {
  const long n = static_cast<long>(p_.size());
  if (masses_unchecked_) find_mass_formula();  // (kick_arrays: the one mass, where there is one)
  HalfKick k = kick_arrays();
  if (list_.built_for(p_)) k.x_at_build = list_.positions_at_build().data(), k.moved_limit2 = 0.25 * list_.skin() * list_.skin();
  k.box = list_.box();
  int moved = 0;
  double v2_max = 0.0, r2_max = 0.0;
#pragma omp parallel reduction(| : moved) reduction(max : v2_max, r2_max) if (n >= kParallelParticles)
  {
    const auto un = static_cast<std::size_t>(n), nt = static_cast<std::size_t>(omp_get_num_threads());
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t share = (un + 8 * nt - 1) / (8 * nt) * 8;  // whole vectors of 8 slots
    const std::size_t lo = std::min(un, tid * share), hi = std::min(un, lo + share);
    const DriftSums sums = half_kick(k, lo, hi, half_dt, dt, part);
    moved |= sums.moved ? 1 : 0;
    v2_max = std::max(v2_max, sums.v2_max), r2_max = std::max(r2_max, sums.r2_max);
  }
  return {moved != 0, v2_max, r2_max};
}

void Engine::wrap_positions() {
  const long n = static_cast<long>(p_.size());
#pragma omp parallel for schedule(static) if (n >= kParallelParticles)
  for (long i = 0; i < n; ++i) s_.periodic.wrap(&p_.x[3 * static_cast<std::size_t>(i)]);
}

void Engine::step(double dt) { advance(dt, false); }

void Engine::run(long steps, double dt) {
  mass_min_ = std::numeric_limits<double>::infinity();  // (fuse_next: no masses written during the run)
  for (double m : p_.mass) mass_min_ = std::min(mass_min_, m);
  for (long k = 0; k < steps; ++k) advance(dt, k + 1 < steps);
}

void Engine::advance(double dt, bool more) {
  // Velocity Verlet: half kick and drift, forces at the new positions, half kick.
  // Where the last step's second half kick forecast this drift (the same forces, dt and
  // spheres, nothing written since) and bounded it within half the skin, the first half
  // kick is done in the force loop, ahead of its rows (DriftAhead): one pass over the
  // spheres fewer, the same operations. Else before it, and the list rebuilt if a sphere
  // left half the skin or some were added. In a run, the last step may have left its
  // second half kick to this loop too (fuse_next): one more pass fewer.
  const bool both = kick_pending_;
  kick_pending_ = false;
  const bool in_loop = both || (forecast_.valid && forecast_.dt == dt && forecast_.spheres == p_.size() && !fluid_coupled_ &&
                                motion_.size() == motion::kStride * p_.size() && list_.built_for(p_));
  const double near_before = near_drift_, skin_before = skin_drift_;
  const long near_builds_before = near_builds_;
  if (both) {
    // the bounds, for the decisions before the loop (the near lists' drift); the exact
    // largest step replaces them after it
    near_drift_ += dt * pending_speed_;
    skin_drift_ = pending_bound_;
    ++drifts_in_loop_, ++fused_kicks_;
  } else if (in_loop) {
    near_drift_ += dt * std::sqrt(forecast_.v2_max);  // as kick<true>
    skin_drift_ = forecast_.bound;
    drift_v2_max_ = forecast_.v2_max;
    ++drifts_in_loop_;
  } else {
    const bool stale = kick<true>(0.5 * dt, dt);
    if (s_.periodic.any()) wrap_positions();
    if (stale) rebuild();
  }
  forecast_.valid = false;
  time_ += dt;
  compute_forces(dt, in_loop, both);
  if (both) {  // the drift's largest speed, as kick<true> and the forecast would have it
    drift_v2_max_ = loop_v2_max_;
    const double step_max = dt * std::sqrt(loop_v2_max_);
    if (near_builds_ == near_builds_before) near_drift_ = near_before + step_max;
    skin_drift_ = skin_drift_after(skin_before, step_max);
  }
  if (more && fuse_next(dt)) {
    kick_pending_ = true;
  } else {
    kick<false>(0.5 * dt, dt);
  }
}

bool Engine::fuse_next(double dt) {
  if (!s_.fuse_half_kicks || !s_.drift_in_force_loop || fluid_coupled_ || !list_.built_for(p_) ||
      motion_.size() != motion::kStride * p_.size())
    return false;
  // The next drift's speeds: this drift's plus a step of accelerations, each at most
  // |g| + (the sphere's contacts) (the largest contact force) / m, with room for the
  // rounding of the sums (a relative 1e-9, far above it).
  const double contacts = static_cast<double>(max_list_degree_ + max_candidate_walls_);
  const double accel = s_.gravity.norm() + contacts * std::sqrt(force2_max_) / mass_min_;
  const double speed = (std::sqrt(drift_v2_max_) + dt * accel) * (1.0 + 1e-9);
  const double bound = skin_drift_after(skin_drift_, dt * speed);
  if (!(bound < 0.5 * list_.skin() * (1.0 - 1e-6))) return false;  // (a NaN too: the next step checks)
  pending_speed_ = speed, pending_bound_ = bound;
  return true;
}

std::vector<double> Engine::contact_counts() const {
  std::vector<double> count(p_.size(), 0.0);
  if (!list_.built_for(p_)) return count;  // no force evaluation on these spheres yet
  sync_near_springs();  // the flags
  for (std::size_t i = 0; i < p_.size(); ++i)
    for (std::size_t k = list_.begin(i); k < list_.end(i); ++k)
      if (list_.in_contact(k)) count[i] += 1, count[list_.neighbor(k)] += 1;
  for (std::size_t i = 0; i < std::min(wall_mask_.size(), p_.size()); ++i) count[i] += __builtin_popcount(wall_mask_[i]);
  return count;
}

std::size_t Engine::near_pairs() const {
  if (!near_valid_) return 0;
  std::size_t n = 0;
  for (const auto& r : near_) n += r.size;
  return n;
}

double Engine::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    e += 0.5 * p_.mass[i] * load(p_.v, i).squaredNorm() + 0.5 * p_.inertia[i] * load(p_.w, i).squaredNorm();
  return e;
}

double Engine::rms_speed() const {
  double s2 = 0.0;
  for (double v : p_.v) s2 += v * v;
  return p_.size() ? std::sqrt(s2 / static_cast<double>(p_.size())) : 0.0;
}

void add_box_walls(Engine& engine, const Vec3& lower, const Vec3& upper) {
  for (int a = 0; a < 3; ++a) {
    Wall lo, hi;
    lo.point = lower;
    lo.normal = Vec3::Unit(a);
    hi.point = upper;
    hi.normal = -Vec3::Unit(a);
    engine.add_wall(lo);
    engine.add_wall(hi);
  }
}

double Engine::contact_energy() const {
  // 8/15 E* sqrt(R*) d^(5/2): the work of the Hertz force 4/3 E* sqrt(R*) d^(3/2)
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 xi = load(p_.x, i);
    for (std::size_t j = i + 1; j < p_.size(); ++j) {
      const double rs = p_.radius[i] + p_.radius[j];
      Vec3 r = xi - load(p_.x, j);
      s_.periodic.nearest_image(r.data());
      const double d = r.norm();
      if (d < rs) {
        const double re = p_.radius[i] * p_.radius[j] / rs, ov = rs - d;
        e += 8.0 / 15.0 * pair_constants(static_cast<int>(p_.type[i]), static_cast<int>(p_.type[j])).e_eff * std::sqrt(re) *
             std::pow(ov, 2.5);
      }
    }
    for (const auto& w : walls_) {
      WallContact wc;
      if (wall_contact(w, xi, p_.radius[i], wc) && wc.gap < p_.radius[i])
        e += 8.0 / 15.0 * wall_constants(static_cast<int>(p_.type[i])).e_eff * std::sqrt(p_.radius[i]) * std::pow(p_.radius[i] - wc.gap, 2.5);
    }
  }
  return e;
}

std::vector<double> Engine::serialize() const {
  // particle arrays, wall history, list (with its history), counters
  std::vector<double> d;
  const std::size_t n = p_.size();
  d.push_back(static_cast<double>(n));
  const std::vector<double> counts = contact_counts();
  for (const auto* a : {&p_.x, &p_.v, &p_.w, &p_.f, &p_.t, &p_.radius, &p_.mass, &p_.inertia, &p_.id, &p_.band,
                        &p_.type, &counts})
    d.insert(d.end(), a->begin(), a->end());
  sync_wall_springs();
  for (std::size_t i = 0; i < n; ++i)  // the wall history per particle, then per wall
    for (const auto& h : wall_history_) d.insert(d.end(), &h[kHistory * i], &h[kHistory * i] + kHistory);
  // the per-particle state blocks, each its stride (0: none) first, so that a restart can
  // tell a different layout, or a block it would not read: the Basset history, then the
  // coupling's self-induced-velocity state
  d.push_back(basset_ ? static_cast<double>(basset_->stride()) : 0.0);
  if (basset_) d.insert(d.end(), basset_->values().begin(), basset_->values().end());
  d.push_back(static_cast<double>(p_.self_induced_stride));
  d.insert(d.end(), p_.self_induced.begin(), p_.self_induced.end());
  d.push_back(skin_);
  d.push_back(static_cast<double>(rebuilds_since_reorder_));
  sync_near_springs();
  const auto l = list_.serialize();
  d.insert(d.end(), l.begin(), l.end());
  return d;
}

void Engine::deserialize(const std::vector<double>& d) {
  const auto n = static_cast<std::size_t>(d.at(0));
  p_.resize(n);
  const std::size_t nw = walls_.size();
  wall_springs_live_ = false;  // the walls' springs come from the checkpoint
  wall_history_.assign(nw, std::vector<double>(kHistory * n, 0.0));
  std::size_t k = 1;
  std::vector<double> counts(n);  // the contact counts: found again from the list (contact_counts)
  for (auto* a : {&p_.x, &p_.v, &p_.w, &p_.f, &p_.t, &p_.radius, &p_.mass, &p_.inertia, &p_.id, &p_.band,
                  &p_.type, &counts}) {
    if (k + a->size() > d.size()) throw std::runtime_error("DEM checkpoint is truncated");
    std::copy(d.begin() + static_cast<long>(k), d.begin() + static_cast<long>(k + a->size()), a->begin());
    k += a->size();
  }
  if (k + kHistory * nw * n > d.size()) throw std::runtime_error("DEM checkpoint is truncated (wall history)");
  for (std::size_t i = 0; i < n; ++i)
    for (auto& h : wall_history_) {
      std::copy(d.begin() + static_cast<long>(k), d.begin() + static_cast<long>(k + kHistory), &h[kHistory * i]);
      k += kHistory;
    }
  // a per-particle state block: its stride (values a particle; 0: none), then its values
  auto read_block = [&](CheckpointLayoutMismatch::Block which, std::size_t stride, std::vector<double>& values,
                        const char* what, const char* differs) {
    const double stored = k < d.size() ? d[k++] : -1.0;
    if (stored != static_cast<double>(stride))
      throw CheckpointLayoutMismatch(which, std::string("the checkpoint's ") + what + " has " +
                                                std::to_string(static_cast<long>(stored)) +
                                                " values per particle, this case's " + std::to_string(stride) + " (" +
                                                differs + " from the run that wrote it)");
    if (k + values.size() > d.size()) throw std::runtime_error(std::string("DEM checkpoint is truncated (") + what + ")");
    std::copy(d.begin() + static_cast<long>(k), d.begin() + static_cast<long>(k + values.size()), values.begin());
    k += values.size();
  };
  std::vector<double> no_history;
  if (basset_) basset_->resize(n);  // every value is read below
  read_block(CheckpointLayoutMismatch::Block::basset, basset_ ? basset_->stride() : 0,
             basset_ ? basset_->values() : no_history, "Basset history",
             "coupling.basset, coupling.basset_window or the particles' stiffness differ");
  read_block(CheckpointLayoutMismatch::Block::self_induced, p_.self_induced_stride, p_.self_induced,
             "self-induced-velocity state", "coupling.self_induced_correction differs");
  skin_ = d.at(k++);
  rebuilds_since_reorder_ = static_cast<long>(d.at(k++));
  near_springs_live_ = false;  // the list's history comes from the checkpoint
  list_.deserialize(std::vector<double>(d.begin() + static_cast<long>(k), d.end()), n);
  wall_candidates_.clear();  // found again from the list's build positions
  near_valid_ = false;       // and the near lists from the positions
  estimate_row_work();       // and so is the threads' split
  find_mass_formula();
  find_list_degree();        // (the bound of Engine::run's fused kicks)
  // walls in contact: those with a non-zero history (clearing a zero one is a no-op, so
  // this reproduces the uninterrupted run exactly)
  wall_mask_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t w = 0; w < nw; ++w)
      for (int q = 0; q < kHistory; ++q)
        if (wall_history_[w][kHistory * i + q] != 0.0) wall_mask_[i] |= static_cast<std::uint16_t>(1u << w);
  prepared_ = true;
  forecast_.valid = false;  // a first kick before the force loop, which checks the skin
  skin_drift_ = std::numeric_limits<double>::infinity();
}

}  // namespace demvof::dem
