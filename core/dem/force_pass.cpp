// Engine::compute_forces, the contact forces of one step, in its parts: the pass's set-up,
// one thread's chunk (its near list, its pair rows, its wall rows) and the sums after it.
// Each contact is evaluated once (half list). A thread owns a contiguous chunk of slots
// and writes forces straight into the particle arrays for the slots of its chunk; a
// reaction on a partner in another chunk (rare after cell reordering) goes to a
// per-thread spill list, applied after the loop by the owner in thread order: no atomics,
// and the same sums for the same thread count (restarts on the same threads are
// bit-identical). docs/dem-kernels.md describes the kernels and their layout.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <omp.h>

#include "dem/contact_batch.hpp"
#include "dem/contact_kernel_avx512.hpp"
#include "dem/dem_engine.hpp"

namespace demvof::dem {

namespace {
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

/// One thread's share of a force pass: its chunk of slots [lo, hi), what it reads, the
/// batches it fills and the sums it keeps (the pass's reductions).
struct Engine::ForcePass {
  // the pass, the same for every thread
  double dt = 0.0, inv_dt = 0.0;
  bool drift = false, both = false;
  bool epsd = false;  // the list keeps a rolling spring
  std::size_t history_stride = 0, types = 1;
  bool near_on = false, near_expired = false;
  double near_margin = 0.0;
  // this thread's chunk and what it reads and writes
  int tid = 0, nthreads = 1;
  std::size_t lo = 0, hi = 0;
  NeighborList::Rows rows{};
  DriftAhead ahead;
  std::vector<Spill>* spill = nullptr;
  WallLoad* loads = nullptr;
  PairBatch batch{};  // zeroed: carry_over copies whole vectors, past the contacts too
  WallBatch walls;
  SphereState state;
  NearRows no_near;
  NearRows* near = nullptr;
  bool make_near = false, read_near = false;
  std::size_t near_end = 0;  // the pairs of a near list made in this pass, so far
  // where the pairs' springs and flags are: read from the near list, at the pair's place
  // in it (in the loop's order), else at its list entry
  double* springs = nullptr;
  unsigned char* holds = nullptr;
  NearWalk walk;
  // the sums
  long contacts = 0, wall_contacts = 0;
  double max_overlap = 0.0, force2 = 0.0;
};

void Engine::compute_forces(double dt, bool drift, bool both) {
  const long n = static_cast<long>(p_.size());
  const std::size_t nw = walls_.size();
  if (wall_mask_.size() != p_.size()) wall_mask_.resize(p_.size(), 0);
  if (wall_candidates_.size() != p_.size()) find_wall_candidates();
  if (masses_unchecked_) find_mass_formula();  // (the particle arrays were open for writing)
  for (auto& w : walls_) w.set_time(time_);  // turning walls stand where they are at this time
  p_.f.resize(3 * p_.size());
  p_.t.resize(3 * p_.size());
  ForcePass pass;
  pass.dt = dt, pass.inv_dt = 1.0 / dt, pass.drift = drift, pass.both = both;
  pass.epsd = s_.rolling_model == RollingModel::epsd;
  pass.history_stride = static_cast<std::size_t>(list_.history_stride());
  pass.types = static_cast<std::size_t>(type_count());
  // the near lists: read them, or make them anew in this pass (the first time, after a
  // rebuild, or once a sphere may have closed half the margin; 32-bit entries)
  pass.near_on = s_.near_lists && list_.entries() < (std::size_t{1} << 32) && p_.size() < (std::size_t{1} << 32);
  pass.near_margin = near_margin();
  pass.near_expired = !near_valid_ || 2.0 * near_drift_ > 0.9 * pass.near_margin;
  long contacts = 0, wall_contacts = 0;
  double max_overlap = 0.0;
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
    ForcePass fp = pass;
    fp.contacts = contacts, fp.wall_contacts = wall_contacts, fp.max_overlap = max_overlap, fp.force2 = force2;
    begin_chunk(fp);
    pair_rows(fp);
    flush_pairs(fp, fp.batch.count);  // the last contacts of the chunk
    wall_rows(fp);
    flush_walls(fp);
    drift_v2 = fp.ahead.v2_max;
    if (fp.make_near) keep_near_pairs(fp);
#pragma omp barrier
    apply_spills(fp);
    contacts = fp.contacts, wall_contacts = fp.wall_contacts, max_overlap = fp.max_overlap, force2 = fp.force2;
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
  near_springs_live_ = pass.near_on;
  wall_springs_live_ = true;
  if (pass.near_on && near_refresh_) {
    near_valid_ = true;
    near_drift_ = 0.0;
    ++near_builds_;
  }
  if (!pass.near_on) near_valid_ = false;
}

// This thread's chunk: equal shares of the estimated work (estimate_row_work), not equal
// numbers of spheres. The split depends only on the list and its build positions, so the
// sums stay the same for the same thread count. Then the step's first half kick ahead of
// the chunk's rows (DriftAhead), the pass's shared buffers, and the chunk's near list.
void Engine::begin_chunk(ForcePass& fp) {
  fp.nthreads = omp_get_num_threads(), fp.tid = omp_get_thread_num();
  fp.rows = list_.rows();
  const int nthreads = fp.nthreads, tid = fp.tid;
  const auto boundary = [&](int t) { return chunk_start(t, nthreads); };
  fp.lo = boundary(tid), fp.hi = boundary(tid + 1);
  const std::size_t lo = fp.lo, hi = fp.hi;
  // The slots of this chunk that rows of the chunks below read (early_) move now, before
  // the barrier that ends the single below.
  DriftAhead& ahead = fp.ahead;
  if (fp.drift) {
    ahead.kick = kick_arrays();
    ahead.half_dt = 0.5 * fp.dt, ahead.dt = fp.dt, ahead.wrap = s_.periodic.any(), ahead.box = s_.periodic;
    ahead.part = fp.both ? KickPart::both : KickPart::first;
    if (early_threads_ == nthreads) {
      ahead.begin(early_[static_cast<std::size_t>(tid)], lo, hi);
    } else {  // (a team other than foreseen: the whole chunk now)
      ahead.move(lo, hi);
    }
  }
#pragma omp single
  {
    const std::size_t nw = walls_.size();
    spills_.resize(static_cast<std::size_t>(nthreads));  // emptied, their room kept: no allocations a step
    for (auto& sp : spills_) sp.clear();
    thread_loads_.assign(static_cast<std::size_t>(nthreads) * nw, WallLoad{});
    // the near lists are made anew by every thread or none (each makes its own chunk's)
    bool chunks_moved = near_.size() != static_cast<std::size_t>(nthreads);
    for (int t = 0; t < nthreads && !chunks_moved; ++t)
      chunks_moved = near_[static_cast<std::size_t>(t)].lo != boundary(t) || near_[static_cast<std::size_t>(t)].hi != boundary(t + 1);
    near_refresh_ = fp.near_on && (fp.near_expired || chunks_moved);
    // a pass that reads the list's rows reads their springs there (and a thread count
    // that changed drops near lists)
    if (!fp.near_on || near_refresh_) sync_near_springs();
    if (fp.near_on) near_.resize(static_cast<std::size_t>(nthreads));
  }
  fp.spill = &spills_[static_cast<std::size_t>(tid)];
  fp.loads = thread_loads_.data() + static_cast<std::size_t>(tid) * walls_.size();
  // this chunk's near list: made in this pass from the whole rows, or read
  fp.near = fp.near_on ? &near_[static_cast<std::size_t>(tid)] : &fp.no_near;
  NearRows& near = *fp.near;
  fp.make_near = fp.near_on && near_refresh_;
  fp.read_near = fp.near_on && !fp.make_near;
  if (fp.make_near) {
    near.lo = lo, near.hi = hi;
    const std::size_t listed = fp.rows.offsets[hi] - fp.rows.offsets[lo];
    near.partner.resize(listed), near.slot.resize(listed), near.entry.resize(listed);
  }
  // A pass that reads the near list walks it as one stream (walk_near_pairs); the others
  // walk the list's whole rows (pair_rows).
  fp.springs = fp.read_near ? near.springs.data() : fp.rows.history;
  fp.holds = fp.read_near ? near.holds.data() : fp.rows.holds;
  // where the batch kernels read the spheres and the pair constants
  SphereState& state = fp.state;
  state.v = p_.v.data(), state.w = p_.w.data(), state.motion = motion_.data();
  state.mass_per_cubed_radius = mass_per_cubed_radius_, state.uniform_radius = uniform_radius_;
  state.constants = pp_.data();
  // what the walk over the near list reads and writes; its start_row starts a row's
  // sums in both walks (the mass from the motion record, whose line the kernel reads)
  NearWalk& walk = fp.walk;
  walk.partner = near.partner.data(), walk.slot = near.slot.data(), walk.size = fp.read_near ? near.size : 0;
  walk.springs = fp.springs, walk.holds = fp.holds, walk.stride = fp.history_stride;
  walk.x = p_.x.data(), walk.radius = p_.radius.data(), walk.type = p_.type.data(), walk.types = fp.types;
  walk.motion = state.motion;
  walk.uniform_radius = uniform_radius_;
  walk.periodic = s_.periodic.any(), walk.box = s_.periodic;
  walk.force = p_.f.data(), walk.torque = p_.t.data();
  for (int e = 0; e < 3; ++e) walk.gravity[e] = s_.gravity[e];
  walk.drift = fp.drift ? &fp.ahead : nullptr;
}

// Evaluate the first `lanes` gathered contacts (kSize of them, or all that are left at
// the end; the rest stays in the batch, in order) and scatter their forces: onto i (this
// chunk's) and the partner j, directly in this chunk, else through the spill list. The
// kernel gives both torques and the largest overlap; the contact counts come from the
// list's flags when they are asked for (contact_counts).
void Engine::flush_pairs(ForcePass& fp, int lanes) {
  PairBatch& batch = fp.batch;
  const int total = batch.count;
  batch.count = lanes;
  fp.max_overlap = std::max(fp.max_overlap, evaluate_batch(batch, fp.state, fp.dt, fp.inv_dt, s_.rolling_model, fp.types == 1));
  fp.force2 = std::max(fp.force2, batch.force2_max);
  // (the arrays and bounds as locals: reached through a reference, they were reloaded
  // after every store through a double*)
  double* const fs = p_.f.data();
  double* const ts = p_.t.data();
  double* const hs = fp.springs;
  const std::size_t stride = fp.history_stride, own_end = fp.hi;
  const bool epsd = fp.epsd;
  std::vector<Spill>& spill = *fp.spill;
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
  fp.contacts += lanes;
  batch.carry_over(lanes, total);
}

// The chunk's pairs: from the near list as one stream when the pass reads it, else the
// list's whole rows, downwards. The rows run downwards, each starting its sphere's sums
// (gravity) before anything adds to them: a pair's reaction goes to its higher slot (half
// list), whose row has then already started, and a lower row's reaction comes after. So
// no pass of its own clears the forces first.
void Engine::pair_rows(ForcePass& fp) {
  const std::size_t lo = fp.lo, hi = fp.hi;
  NearWalk& walk = fp.walk;
  PairBatch& batch = fp.batch;
  if (fp.read_near) {
    std::size_t next_row = hi;
    for (std::size_t m = 0; m < walk.size;) {
      m = walk_near_pairs(walk, m, next_row, batch);
      if (batch.count >= PairBatch::kSize) flush_pairs(fp, PairBatch::kSize);
    }
    walk.reach(lo);
    while (next_row > lo) walk.start_row(--next_row);  // the rows below the last near pair
    return;
  }
  // The arrays as raw pointers private to the thread (in registers, not reloaded through
  // the shared particle arrays after each store).
  const NeighborList::Rows rows = fp.rows;
  const double* const x = p_.x.data();
  const double* const radius = p_.radius.data();
  const double* const type = p_.type.data();
  const bool periodic = s_.periodic.any();
  const PeriodicBox box = s_.periodic;
  const std::size_t nt_types = fp.types, history_stride = fp.history_stride;
  const bool epsd = fp.epsd, make_near = fp.make_near;
  const double near_margin = fp.near_margin;
  double* const springs = fp.springs;
  unsigned char* const holds = fp.holds;
  std::uint32_t* const near_partners = fp.near->partner.data();
  std::uint32_t* const near_entries = fp.near->entry.data();
  std::uint32_t* const near_slots = fp.near->slot.data();
  std::size_t near_end = 0;  // the pairs so far, in the loop's order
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
  const bool fetch_ahead = rows.offsets[p_.size()] > p_.size();
  const auto prefetch_list = [&](std::size_t row) __attribute__((always_inline)) {
    const std::size_t b = rows.offsets[row];
    __builtin_prefetch(rows.neighbors + b);
    __builtin_prefetch(rows.history + history_stride * b, 1);
    __builtin_prefetch(rows.history + history_stride * b + 8, 1);
    __builtin_prefetch(rows.holds + b, 1);
  };
  for (std::size_t i = hi; i-- > lo;) {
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
      if (q >= PairBatch::kSize) flush_pairs(fp, PairBatch::kSize);
    }
  }
  fp.near_end = near_end;
}

// The wall batch: its contacts evaluated, their forces added to the spheres (all in this
// chunk) and their reactions, with the moment about the wall's point, to the walls' loads
// (a turning wall's load is the particles' load on an impeller).
void Engine::flush_walls(ForcePass& fp) {
  WallBatch& walls = fp.walls;
  if (walls.count == 0) return;
  evaluate_wall_batch(walls, fp.state, pw_.data(), fp.dt, fp.inv_dt, s_.rolling_model, fp.types == 1);
  fp.force2 = std::max(fp.force2, walls.force2_max);
  // (the walls' loads in plain doubles: as Eigen vectors their sums went through the
  // stack, two values stored apart and loaded as one, which the store buffer cannot
  // forward; the same operations in the same order)
  // The load of the wall of the last contacts is summed in registers while the contacts
  // stay on it (most do: the floor's spheres come in a run): through memory, each sum
  // waited for the store of the one before. The same sums in the same order.
  double* const fs = p_.f.data();
  double* const ts = p_.t.data();
  WallLoad* const loads = fp.loads;
  const bool epsd = fp.epsd;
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
}

// The walls, after the pairs and upwards (their springs, in wall_springs_, are kept in
// this order), for the spheres that may touch one (find_wall_candidates lists them): each
// contact's geometry here, its forces in the wall batch (flush_walls). Not in the pair
// rows: the spheres' sums then take the walls' share at a point that depends on when the
// pairs' batch filled, which differs with and without the near lists. (A wall row's walls
// are those it had at find_wall_candidates: its contacts since are among them, and a
// contact lost since is checked in vain.)
void Engine::wall_rows(ForcePass& fp) {
  const std::size_t lo = fp.lo, hi = fp.hi;
  const double* const x = p_.x.data();
  const double* const radius = p_.radius.data();
  const double* const type = p_.type.data();
  const SphereState& state = fp.state;
  const std::size_t nt_types = fp.types;
  WallBatch& walls = fp.walls;
  long wall_contacts = fp.wall_contacts;
  double max_overlap = fp.max_overlap;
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
    if (walls.count + (wall_row_start_[r + 1] - wall_row_start_[r]) > WallBatch::kSize) flush_walls(fp);  // (its walls' count)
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
  fp.wall_contacts = wall_contacts;
  fp.max_overlap = max_overlap;
}

// A near list made in this pass: its pairs take their springs and flags along.
void Engine::keep_near_pairs(ForcePass& fp) {
  NearRows& near = *fp.near;
  const NeighborList::Rows& rows = fp.rows;
  const std::size_t history_stride = fp.history_stride, near_end = fp.near_end;
  near.size = near_end;
  near.springs.resize(history_stride * near_end);
  near.holds.resize(near_end);
  for (std::size_t m = 0; m < near_end; ++m) {
    const std::size_t k = near.entry[m];
    std::copy_n(rows.history + history_stride * k, history_stride, &near.springs[history_stride * m]);
    near.holds[m] = rows.holds[k];
  }
}

// Spilled reactions onto this thread's chunk, from every thread in thread order (after
// the barrier that ends every chunk's rows).
void Engine::apply_spills(const ForcePass& fp) {
  for (const auto& sp : spills_)
    for (const auto& e : sp)
      if (e.slot >= fp.lo && e.slot < fp.hi) {
        for (int q = 0; q < 3; ++q) p_.f[3 * e.slot + q] += e.force[q], p_.t[3 * e.slot + q] += e.torque[q];
      }
}

}  // namespace demvof::dem
