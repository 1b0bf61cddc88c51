#include "vof/vof_advection.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "vof/plic.hpp"

namespace demvof {

namespace {
// Cells with alpha within this of 0 or 1 carry no interface: their flux is alpha * volume.
constexpr double kInterfaceTol = 1e-12;
}  // namespace

void VofAdvection::register_keys(Schema& s) {
  s.add_section("vof", "Geometric VOF transport of the liquid fraction alpha.");
  s.add({.key = "vof.enabled", .type = ValueType::boolean, .description = "Transport the interface",
         .default_value = Value{true}});
  s.add({.key = "vof.normal", .type = ValueType::choice,
         .description = "Interface normal: `mixed` (Mixed Youngs-Centred, Aulisa et al. 2007) or `youngs` "
                        "(Youngs 1982; first order, stalls in diagonal translation, see docs/validation.md)",
         .default_value = Value{std::string("mixed")}, .choices = {"mixed", "youngs"}});
  s.add({.key = "vof.track_shape_error", .type = ValueType::boolean,
         .description = "Keep the initial field and report `shape_error` = sum|alpha - alpha_0| / sum alpha_0 "
                        "(for flows that bring the interface back: reversed or periodic)",
         .default_value = Value{false}});
  s.add({.key = "vof.cfl", .type = ValueType::real,
         .description = "Target Courant number of the adaptive step (the split scheme is bounded up to 0.5)",
         .default_value = Value{0.4}, .min = 0.0, .max = 0.5, .min_exclusive = true});
}

VofAdvection::VofAdvection(const CaseParameters& p)
    : shape_(InitialShape::from_case(p)),
      cfl_(p.real("vof.cfl")),
      normal_(p.string("vof.normal") == "youngs" ? Normal::youngs : Normal::mixed),
      track_shape_error_(p.boolean("vof.track_shape_error")) {}

std::string VofAdvection::description() const {
  std::ostringstream s;
  s << "PLIC (" << (normal_ == Normal::youngs ? "Youngs" : "mixed Youngs-centred") << " normals), Weymouth-Yue conservative split advection, CFL " << cfl_;
  return s.str();
}

void VofAdvection::setup(State& state) {
  const Grid& g = state.grid;
  state.fields.add(g, "alpha", FieldLocation::cell, true);
  if (track_shape_error_) state.fields.add(g, "alpha_initial", FieldLocation::cell, true);
  for (auto* w : {&cc_, &mx_, &my_, &mz_, &plane_, &flux_, &vflux_, &divsum_}) *w = g.make_field(0.0);
  if (!fill_ghosts_) fill_ghosts_ = [](const Grid& grid, std::vector<double>& f) { grid.fill_ghosts(f); };
  state.outputs.push_back({"alpha", 1, [&state](std::vector<double>& out) {
                             out = interior_copy(state.grid, state.fields.get("alpha"));
                           }});
}

void VofAdvection::initialize(State& state) {
  const Grid& g = state.grid;
  auto& alpha = state.fields.get("alpha");
  shape_.fill(g, alpha);
  g.fill_ghosts(alpha);
  double v = 0.0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) v += alpha[g.index(i, j, k)];
  initial_volume_ = v * g.cell_volume();
  if (track_shape_error_) state.fields.get("alpha_initial") = alpha;
}

TimeStepBound VofAdvection::time_step_bound(const State& state) const {
  TimeStepBound b;
  if (state.speed_bound <= 0.0) return b;
  const double h = state.grid.h();
  b.target = cfl_ * h / state.speed_bound;
  b.safe = kMaxCfl * h / state.speed_bound;
  std::ostringstream r;
  r << "vof CFL " << cfl_;
  b.reason = r.str();
  return b;
}

Vec3 youngs_normal(const Grid& g, const std::vector<double>& a, int i, int j, int k) {
  static constexpr double w[3] = {1.0, 2.0, 1.0};
  Vec3 m = Vec3::Zero();
  for (int c = -1; c <= 1; ++c)
    for (int b = -1; b <= 1; ++b) {
      const double wt = w[b + 1] * w[c + 1];
      m[0] -= wt * (a[g.index(i + 1, j + b, k + c)] - a[g.index(i - 1, j + b, k + c)]);
      m[1] -= wt * (a[g.index(i + b, j + 1, k + c)] - a[g.index(i + b, j - 1, k + c)]);
      m[2] -= wt * (a[g.index(i + b, j + c, k + 1)] - a[g.index(i + b, j + c, k - 1)]);
    }
  return m;
}

Vec3 mixed_youngs_centred_normal(const Grid& g, const std::vector<double>& a, int i, int j, int k) {
  // Aulisa, Manservisi, Scardovelli & Zaleski (2007), J. Comput. Phys. 225, 2301-2319.
  // Centred-columns (CC) candidate along axis c: the interface seen as a height
  // function over the two transverse axes; its c-component is +-1 and the others are
  // central differences of column sums. All candidates are L1-normalised.
  auto at = [&](int c, int p, int q, int r) {
    // value at offset p along c, q along (c+1)%3, r along (c+2)%3
    int o[3];
    o[c] = p;
    o[(c + 1) % 3] = q;
    o[(c + 2) % 3] = r;
    return a[g.index(i + o[0], j + o[1], k + o[2])];
  };
  Vec3 best = Vec3::Zero();
  double best_score = -1.0;
  for (int c = 0; c < 3; ++c) {
    // A column along an axis one cell thick (2D-like cases) sees the same cell on both
    // sides: no height function exists there, and its candidate would claim a normal
    // along that axis.
    if (g.n(c) == 1) continue;
    const int t1 = (c + 1) % 3, t2 = (c + 2) % 3;
    const double below = at(c, -1, 0, 0) + at(c, -1, -1, 0) + at(c, -1, 1, 0) + at(c, -1, 0, -1) + at(c, -1, 0, 1);
    const double above = at(c, 1, 0, 0) + at(c, 1, -1, 0) + at(c, 1, 1, 0) + at(c, 1, 0, -1) + at(c, 1, 0, 1);
    Vec3 m;
    m[c] = below > above ? 1.0 : -1.0;  // liquid on the -c side: normal points to +c
    double h1m = 0, h1p = 0, h2m = 0, h2p = 0;
    for (int p = -1; p <= 1; ++p) {
      h1m += at(c, p, -1, 0);
      h1p += at(c, p, 1, 0);
      h2m += at(c, p, 0, -1);
      h2p += at(c, p, 0, 1);
    }
    m[t1] = 0.5 * (h1m - h1p);
    m[t2] = 0.5 * (h2m - h2p);
    m /= m.lpNorm<1>();
    if (std::abs(m[c]) > best_score) best_score = std::abs(m[c]), best = m;
  }
  Vec3 y = youngs_normal(g, a, i, j, k);
  const double ny = y.lpNorm<1>();
  if (ny < 1e-30) return best;
  y /= ny;
  // Youngs is preferred where the best column is steeper than Youngs' own dominant
  // direction (interfaces near 45 degrees, where height columns are poor).
  return best_score > y.cwiseAbs().maxCoeff() ? y : best;
}

void VofAdvection::reconstruct(const Grid& g, const std::vector<double>& alpha) {
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const double f = alpha[c];
        if (f <= kInterfaceTol || f >= 1.0 - kInterfaceTol) {
          mx_[c] = my_[c] = mz_[c] = 0.0;
          continue;
        }
        Vec3 m = normal_ == Normal::youngs ? youngs_normal(g, alpha, i, j, k)
                                           : mixed_youngs_centred_normal(g, alpha, i, j, k);
        if (m.lpNorm<1>() < 1e-14) m = Vec3(0, 0, 1);  // isolated fragment: any plane keeps volume
        mx_[c] = m[0];
        my_[c] = m[1];
        mz_[c] = m[2];
        plane_[c] = plic::plane_constant(m, f);
      }
  // periodic donors across the boundary need the planes of the wrapped cells
  for (auto* w : {&mx_, &my_, &mz_, &plane_}) g.fill_ghosts(*w);
}

void VofAdvection::sweep(State& state, int d, double dt, const std::vector<double>* eps, VofSweepHook* hook) {
  const Grid& g = state.grid;
  auto& alpha = state.fields.get("alpha");
  const auto& u = state.fields.get(face_velocity_name(d));
  fill_ghosts_(g, alpha);
  reconstruct(g, alpha);
  const double lambda = dt / g.h();
  const long sd = g.stride(d);
  const int nd = g.n(d);
  const double* whole = whole_faces_[static_cast<std::size_t>(d)];
  const std::vector<double>* fe = face_eps_ ? face_eps_ : eps;

  // Geometric fluxes (in units of cell volume) through the low face of every cell and
  // through the high boundary face: the liquid in the slab of the donor cell that the
  // face velocity sweeps during dt.
  Index3 hi = g.cells();
  hi[static_cast<std::size_t>(d)] = nd + 1;
#pragma omp parallel for collapse(2)
  for (int k = 0; k < hi[2]; ++k)
    for (int j = 0; j < hi[1]; ++j)
      for (int i = 0; i < hi[0]; ++i) {
        const long f = g.index(i, j, k);
        // signed Courant number of this face, times the face porosity
        const double ef = !eps || (whole && whole[f] > 0.5) ? 1.0 : 0.5 * ((*fe)[f - sd] + (*fe)[f]);
        const double s = u[f] * lambda * ef;
        vflux_[f] = s;
        if (s == 0.0) {
          flux_[f] = 0.0;
          continue;
        }
        const long donor = s > 0.0 ? f - sd : f;
        const double ad = alpha[donor];
        double frac = ad;
        if (ad > kInterfaceTol && ad < 1.0 - kInterfaceTol) {
          const Vec3 m(mx_[donor], my_[donor], mz_[donor]);
          Vec3 lo(0, 0, 0), w(1, 1, 1);
          // The fluid that crosses the face, eps_f u dt h^2, fills a slab of the donor as
          // deep as that volume over the donor's porosity: with the velocity's slab alone,
          // a packed donor (eps 0.4) next to an open one lost up to 1.75 times the liquid
          // it held near the face, and alpha went to -1e-3 where a swarm entered water.
          const double c = std::clamp(u[f] * lambda * (eps ? ef / (*eps)[donor] : 1.0), -1.0, 1.0);
          lo[d] = c > 0.0 ? 1.0 - c : 0.0;
          w[d] = std::abs(c);
          frac = plic::sub_box_fraction(m, plane_[donor], lo, w);
        }
        flux_[f] = s * frac;
      }

  if (hook) hook->fluxes_ready(d, flux_, vflux_);
  // Liquid through the two boundary faces along d (walls: zero; a periodic axis: the
  // same face twice, cancelling exactly): what leaves through open sides.
  if (g.boundary(d) != BoundaryKind::periodic) {
    const int a1 = (d + 1) % 3, a2 = (d + 2) % 3;
    double out = 0.0;
    for (int q = 0; q < g.n(a2); ++q)
      for (int r = 0; r < g.n(a1); ++r) {
        int ijk[3];
        ijk[a1] = r, ijk[a2] = q, ijk[d] = 0;
        const long f0 = g.index(ijk[0], ijk[1], ijk[2]);
        out += flux_[static_cast<std::size_t>(f0 + nd * sd)] - flux_[static_cast<std::size_t>(f0)];
      }
    outflow_ += out * g.cell_volume();
  }
  // Conservative update with Weymouth & Yue's dilation term: cc (frozen at the start of
  // the step) times the directional divergence of the volume flux; it sums to zero over
  // the three sweeps for a divergence-free field, so the total stays exact. In a porous
  // medium the liquid volume of a cell is eps * alpha (eps frozen during the sweeps).
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const double dv = vflux_[c + sd] - vflux_[c];
        const double change = -(flux_[c + sd] - flux_[c]) + cc_[c] * dv;
        alpha[c] += eps ? change / (*eps)[c] : change;
        divsum_[c] += dv;
      }
  if (hook) hook->alpha_updated(d);
}

void VofAdvection::advance(State& state, double dt) { transport(state, dt, nullptr, nullptr, nullptr); }

void VofAdvection::transport(State& state, double dt, const std::vector<double>* eps_old,
                             const std::vector<double>* eps_new, VofSweepHook* hook) {
  const Grid& g = state.grid;
  auto& alpha = state.fields.get("alpha");
  const long n = static_cast<long>(alpha.size());
#pragma omp parallel for
  for (long c = 0; c < n; ++c) {
    cc_[static_cast<std::size_t>(c)] = alpha[static_cast<std::size_t>(c)] > 0.5 ? 1.0 : 0.0;
    divsum_[static_cast<std::size_t>(c)] = 0.0;
  }
  // Alternate the sweep order every step (Strang-like permutation) to cancel the
  // directional bias of splitting; the order is a function of the step number only.
  const int first = static_cast<int>(state.step % 3);
  for (int s = 0; s < 3; ++s) sweep(state, (first + s) % 3, dt, eps_old, hook);
  // The dilation terms added cc * sum_d div_d(V), which is zero (or, in a porous medium,
  // the porosity change) only as far as the pressure solve made the velocity
  // divergence-free. Taking exactly that sum back makes the step conservative to
  // round-off whatever the solver tolerance: eps_new alpha_new = eps_old alpha_old - sum
  // of the liquid fluxes. A full cell then stays full up to the divergence error.
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        if (eps_old && eps_new)
          alpha[c] = ((*eps_old)[c] * alpha[c] - cc_[c] * divsum_[c]) / (*eps_new)[c];
        else
          alpha[c] -= cc_[c] * divsum_[c];
      }
  fill_ghosts_(g, alpha);
}

void VofAdvection::diagnostics(const State& state, Diagnostics& out) const {
  const Grid& g = state.grid;
  const auto& alpha = state.fields.get("alpha");
  const std::vector<double>* a0 = track_shape_error_ ? &state.fields.get("alpha_initial") : nullptr;
  double v = 0.0, amin = 1.0, amax = 0.0, err = 0.0;
  long interface_cells = 0;
#pragma omp parallel for collapse(2) reduction(+ : v, err, interface_cells) reduction(min : amin) reduction(max : amax)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const double f = alpha[c];
        if (a0) err += std::abs(f - (*a0)[c]);
        v += eps_ ? (*eps_)[c] * f : f;
        amin = std::min(amin, f);
        amax = std::max(amax, f);
        interface_cells += (f > kInterfaceTol && f < 1.0 - kInterfaceTol);
      }
  v *= g.cell_volume();
  out.emplace_back("liquid_volume", v);
  // conservation error: what is in the box plus what left through open sides, against the start
  out.emplace_back("liquid_volume_drift", initial_volume_ > 0 ? (v + outflow_ - initial_volume_) / initial_volume_ : 0.0);
  out.emplace_back("liquid_outflow", outflow_);
  out.emplace_back("alpha_min", amin);
  out.emplace_back("alpha_max", amax);
  out.emplace_back("interface_cells", static_cast<double>(interface_cells));
  if (a0) out.emplace_back("shape_error", initial_volume_ > 0 ? err * g.cell_volume() / initial_volume_ : 0.0);
}

CheckpointScalars VofAdvection::checkpoint_scalars() const {
  return {{"initial_volume", initial_volume_}, {"outflow", outflow_}};
}

void VofAdvection::restore_scalars(const CheckpointScalars& s) {
  for (const auto& [k, v] : s) {
    if (k == "initial_volume") initial_volume_ = v;
    if (k == "outflow") outflow_ = v;
  }
}

}  // namespace demvof
