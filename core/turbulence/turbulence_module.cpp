#include "turbulence/turbulence_module.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <iostream>
#include <sstream>

#include "common/error.hpp"
#include "turbulence/realizability.hpp"

namespace demvof {

namespace {
constexpr const char* kK = "turbulent_kinetic_energy";
constexpr const char* kEps = "turbulent_dissipation";
constexpr const char* kNut = "turbulent_viscosity";
constexpr double kKFloor = 1e-14;    // m^2/s^2: "no turbulence"
constexpr double kEpsFloor = 1e-14;  // m^2/s^3
// (i, j) of the six stress components xx yy zz xy xz yz
constexpr int kI[6] = {0, 1, 2, 0, 0, 1}, kJ[6] = {0, 1, 2, 1, 2, 2};
inline int sym(int i, int j) {
  static constexpr int m[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
  return m[i][j];
}

TurbulenceModel parse_model(const std::string& s) {
  if (s == "k_epsilon") return TurbulenceModel::k_epsilon;
  if (s == "rsm") return TurbulenceModel::rsm;
  if (s == "wale") return TurbulenceModel::wale;
  if (s == "laminar") return TurbulenceModel::laminar;
  // the schema admits only the names above; a name added there and not here must not
  // run as laminar
  throw std::invalid_argument("unknown turbulence model '" + s + "' (choices: laminar, k_epsilon, rsm, wale)");
}

// Copy the ghosts of periodic axes from the cells they wrap, ghosts of the other axes
// included (so the values set beyond a wall reach the corner ghosts an edge mean reads).
void wrap_periodic(const Grid& g, std::vector<double>& f) {
  const int gh = g.ghost();
  for (int d = 0; d < 3; ++d) {
    if (g.boundary(d) != BoundaryKind::periodic) continue;
    for (int k = -gh; k < g.nz() + gh; ++k)
      for (int j = -gh; j < g.ny() + gh; ++j)
        for (int i = -gh; i < g.nx() + gh; ++i) {
          int s[3] = {i, j, k};
          if (s[d] >= 0 && s[d] < g.n(d)) continue;
          s[d] = ((s[d] % g.n(d)) + g.n(d)) % g.n(d);
          f[static_cast<std::size_t>(g.index(i, j, k))] = f[static_cast<std::size_t>(g.index(s[0], s[1], s[2]))];
        }
  }
}

template <class F>
void for_cells(const Grid& g, F&& f) {
#pragma omp parallel for collapse(2)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) f(g.index(i, j, k));
}
}  // namespace

const char* TurbulenceModule::stress_name(int c) {
  static const char* names[6] = {"reynolds_stress_xx", "reynolds_stress_yy", "reynolds_stress_zz",
                                 "reynolds_stress_xy", "reynolds_stress_xz", "reynolds_stress_yz"};
  return names[c];
}

void TurbulenceModule::register_keys(Schema& s) {
  s.add_section("turbulence", "Turbulence model of the two-phase flow (docs/theory.md, Turbulence).");
  s.add({.key = "turbulence.model", .type = ValueType::choice,
         .description = "`laminar` (none), `k_epsilon` (standard k-epsilon), `rsm` (Reynolds-stress model: LRR "
                        "pressure-strain with Gibson-Launder wall reflection, generalised-gradient diffusion) or "
                        "`wale` (LES, WALE sub-grid viscosity)",
         .default_value = Value{std::string("laminar")}, .choices = {"laminar", "k_epsilon", "rsm", "wale"}});
  s.add({.key = "turbulence.wall_functions", .type = ValueType::boolean,
         .description = "Log-law wall functions with a scalable y* on no-slip box sides and geometry walls "
                        "(k_epsilon, rsm); false: the walls see the molecular viscosity only",
         .default_value = Value{true}});
  s.add({.key = "turbulence.realizability_limiter", .type = ValueType::boolean,
         .description = "k_epsilon: cap the eddy viscosity at k / (3 lambda_max(S)) so that no Boussinesq normal "
                        "stress turns negative (the RSM always projects its stresses onto the realisable set)",
         .default_value = Value{true}});
  s.add({.key = "turbulence.cross_diffusion", .type = ValueType::boolean,
         .description = "RSM: the off-diagonal terms C_s (k / epsilon) R_kl, k != l, of Daly & Harlow's diffusion "
                        "tensor (and C_eps's for epsilon); false keeps its diagonal only",
         .default_value = Value{true}});
  s.add({.key = "turbulence.initial_velocity_scale", .type = ValueType::real, .dim = Dimension::velocity,
         .description = "Initial turbulence: r.m.s. velocity u' (k = 3/2 u'^2, isotropic stresses)",
         .default_value = Value{1e-3}, .min = 0.0, .min_exclusive = true});
  s.add({.key = "turbulence.initial_length_scale", .type = ValueType::real, .dim = Dimension::length,
         .description = "Initial turbulence: length scale l (epsilon = C_mu^(3/4) k^(3/2) / l)",
         .default_value = Value{0.01}, .min = 0.0, .min_exclusive = true});
  s.add({.key = "turbulence.max_viscosity_ratio", .type = ValueType::real,
         .description = "Bound on nu_t / nu: epsilon is kept at least C_mu k^2 / (ratio nu), and each time it acts "
                        "is counted (the fluid's viscous step is explicit: one air cell at 1e5 nu set it to 1e-6 s)",
         .default_value = Value{1e3}, .min = 1.0});
  s.add({.key = "turbulence.limiter_warning", .type = ValueType::real,
         .description = "Share of the fluid cells above which a limiter acting in 10 steps running prints a warning",
         .default_value = Value{0.01}, .min = 0.0, .max = 1.0});
  s.add_check([](const CaseParameters& p) {
    if (p.string("turbulence.model") == "laminar") return;
    if (p.string("flow.model") != "two_phase")
      p.fail("turbulence.model", "a turbulence model needs the fluid solver (flow.model = \"two_phase\")");
    if (!p.boolean("fluid.viscous")) p.fail("turbulence.model", "a turbulence model needs fluid.viscous = true");
  });
}

TurbulenceModule::TurbulenceModule(const CaseParameters& p)
    : model_(parse_model(p.string("turbulence.model"))),
      bc_(FluidBoundaries::from_case(p)),
      wall_functions_(p.boolean("turbulence.wall_functions")),
      realizability_limiter_(p.boolean("turbulence.realizability_limiter")),
      cross_diffusion_(p.boolean("turbulence.cross_diffusion")),
      u0_(p.real("turbulence.initial_velocity_scale")),
      l0_(p.real("turbulence.initial_length_scale")),
      max_viscosity_ratio_(p.real("turbulence.max_viscosity_ratio")),
      warn_fraction_(p.real("turbulence.limiter_warning")) {
  props_.rho_liquid = p.real("fluid.liquid_density");
  props_.rho_gas = p.real("fluid.gas_density");
  props_.mu_liquid = p.real("fluid.liquid_viscosity");
  props_.mu_gas = p.real("fluid.gas_viscosity");
}

std::string TurbulenceModule::description() const {
  std::ostringstream s;
  switch (model_) {
    case TurbulenceModel::k_epsilon: s << "standard k-epsilon"; break;
    case TurbulenceModel::rsm:
      s << "Reynolds-stress model (LRR-IP + Gibson-Launder wall reflection, GGD diffusion" << (cross_diffusion_ ? "" : " without cross terms") << ")";
      break;
    case TurbulenceModel::wale: s << "LES, WALE sub-grid viscosity (C_w " << C_.c_w << ")"; break;
    case TurbulenceModel::laminar: s << "laminar"; break;
  }
  if (model_ == TurbulenceModel::k_epsilon || model_ == TurbulenceModel::rsm) {
    s << (wall_functions_ ? ", log-law wall functions (scalable y*)" : ", no wall functions");
    if (model_ == TurbulenceModel::k_epsilon && realizability_limiter_) s << ", realisability limiter";
    s << ", upwind transport, implicit destruction";
  }
  s << "; " << walls_.wall_cells << " wall cells";
  if (impeller_) s << ", and those of the turning impeller each step";
  return s.str();
}

void TurbulenceModule::setup(State& state) {
  const Grid& g = state.grid;
  if (!state.fields.has(face_velocity_name(0)))
    throw InputError("", 0, "turbulence.model", "a turbulence model needs the fluid solver");
  const bool transported = model_ == TurbulenceModel::k_epsilon || model_ == TurbulenceModel::rsm;
  if (model_ == TurbulenceModel::k_epsilon) state.fields.add(g, kK, FieldLocation::cell, true);
  if (model_ == TurbulenceModel::rsm)
    for (int c = 0; c < 6; ++c) state.fields.add(g, stress_name(c), FieldLocation::cell, true);
  if (transported) state.fields.add(g, kEps, FieldLocation::cell, true);
  // checkpointed with what the fluid reads of the RSM, and nu_t with the module's arrays:
  // a restart continues from them instead of recomputing them from the restored state
  // (the step that wrote them took its wall gradients from the step's start)
  state.fields.add(g, kNut, FieldLocation::cell, true);
  if (model_ == TurbulenceModel::rsm)
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) state.fields.add(g, TwoPhaseFlow::turbulent_stress_name(i, j), FieldLocation::cell, true);
  // which cell edges lie in the fluid: the RSM's stress vanishes on the others, and the
  // fluid keeps the wall functions' edge viscosity there (every model)
  for (int a = 0; a < 3; ++a) state.fields.add(g, TwoPhaseFlow::turbulent_stress_edge_name(a), FieldLocation::cell, false);
  rho_ = nu_ = nut_ = k_tmp_ = eps_tmp_ = g.make_field(0.0);
  if (model_ == TurbulenceModel::k_epsilon) production_ = g.make_field(0.0);
  for (auto& a : grad_) a = g.make_field(0.0);
  for (auto& a : gamma_) a = g.make_field(0.0);
  if (model_ == TurbulenceModel::rsm)
    for (auto& a : gamma_eps_) a = g.make_field(0.0);
  if (model_ == TurbulenceModel::rsm && cross_diffusion_)
    for (int p = 0; p < 3; ++p) cross_r_[static_cast<std::size_t>(p)] = cross_eps_[static_cast<std::size_t>(p)] = g.make_field(0.0);
  if (model_ == TurbulenceModel::rsm)
    for (auto& a : r_tmp_) a = g.make_field(0.0);

  state.outputs.push_back({kNut, 1, [&state](std::vector<double>& out) { out = interior_copy(state.grid, state.fields.get(kNut)); }});
  if (transported) {
    state.outputs.push_back({kEps, 1, [&state](std::vector<double>& out) { out = interior_copy(state.grid, state.fields.get(kEps)); }});
    const bool rsm = model_ == TurbulenceModel::rsm;
    state.outputs.push_back({kK, 1, [&state, rsm](std::vector<double>& out) {
                               if (!rsm) {
                                 out = interior_copy(state.grid, state.fields.get(kK));
                                 return;
                               }
                               const auto xx = interior_copy(state.grid, state.fields.get(stress_name(0)));
                               const auto yy = interior_copy(state.grid, state.fields.get(stress_name(1)));
                               const auto zz = interior_copy(state.grid, state.fields.get(stress_name(2)));
                               out.resize(xx.size());
                               for (std::size_t m = 0; m < xx.size(); ++m) out[m] = 0.5 * (xx[m] + yy[m] + zz[m]);
                             }});
  }
  if (model_ == TurbulenceModel::rsm)
    for (int c = 0; c < 6; ++c)
      state.outputs.push_back({stress_name(c), 1, [&state, c](std::vector<double>& out) {
                                 out = interior_copy(state.grid, state.fields.get(stress_name(c)));
                               }});
}

void TurbulenceModule::initialize(State& state) {
  const double k0 = 1.5 * u0_ * u0_;
  const double e0 = std::pow(C_.c_mu, 0.75) * std::pow(k0, 1.5) / l0_;
  if (model_ == TurbulenceModel::k_epsilon) {
    auto& k = state.fields.get(kK);
    std::fill(k.begin(), k.end(), k0);
  }
  if (model_ == TurbulenceModel::rsm)
    for (int c = 0; c < 6; ++c) {
      auto& r = state.fields.get(stress_name(c));
      std::fill(r.begin(), r.end(), c < 3 ? 2.0 / 3.0 * k0 : 0.0);
    }
  if (model_ == TurbulenceModel::k_epsilon || model_ == TurbulenceModel::rsm) {
    auto& e = state.fields.get(kEps);
    std::fill(e.begin(), e.end(), e0);
  }
}

void TurbulenceModule::prepare(State& state) {
  const Grid& g = state.grid;
  walls_ = WallLayout::build(g, bc_,
                             {&state.fields.get(TwoPhaseFlow::open_fraction_name(0)), &state.fields.get(TwoPhaseFlow::open_fraction_name(1)),
                              &state.fields.get(TwoPhaseFlow::open_fraction_name(2))});
  for (int a = 0; a < 3; ++a) {
    auto& e = state.fields.get(TwoPhaseFlow::turbulent_stress_edge_name(a));
    const auto& in = walls_.edge_in_fluid[static_cast<std::size_t>(a)];
    for (std::size_t m = 0; m < e.size(); ++m) e[m] = in[m];
  }
  fixed_walls_ = walls_.walls;
  impeller_ = state.fields.has(impeller_face_name(0)) && wall_functions_ && model_ != TurbulenceModel::wale;
  impeller_walls_.assign(walls_.walls.size(), 0);
  if (impeller_) mark_impeller_walls(state);
  fluid_cells_ = 0;
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) fluid_cells_ += walls_.fluid[static_cast<std::size_t>(g.index(i, j, k))];
  mixture(state);  // the diagnostics read nu before the first step
  if (restored_) return;  // nu_t, turbulent_viscosity and the RSM's stress came with the checkpoint
  // the eddy viscosity of the initial state, for the first step
  velocity_gradient(state);
  if (wall_functions_ && model_ != TurbulenceModel::wale) wall_gradients(state);
  update_viscosity(state);
  publish(state);
}

CheckpointArrays TurbulenceModule::checkpoint_arrays() const { return {{"eddy_viscosity", nut_}}; }

void TurbulenceModule::restore_arrays(const CheckpointArrays& arrays) {
  for (const auto& [name, values] : arrays)
    if (name == "eddy_viscosity" && values.size() == nut_.size()) nut_ = values, restored_ = true;
}

void TurbulenceModule::mixture(const State& state) {
  const auto& a = state.fields.get("alpha");
  const long n = static_cast<long>(a.size());
#pragma omp parallel for
  for (long c = 0; c < n; ++c) {
    const double al = std::clamp(a[static_cast<std::size_t>(c)], 0.0, 1.0);
    rho_[static_cast<std::size_t>(c)] = props_.rho(al);
    nu_[static_cast<std::size_t>(c)] = props_.mu(al) / props_.rho(al);
  }
}

void TurbulenceModule::velocity_gradient(const State& state) {
  // du_i/dx_j at cell centres from the MAC faces: the normal derivatives across the
  // cell, the others as central differences of the cell-centre velocities
  const Grid& g = state.grid;
  const double* u[3] = {state.fields.get("u_x").data(), state.fields.get("u_y").data(), state.fields.get("u_z").data()};
  const double ih = 1.0 / g.h();
  for_cells(g, [&](long c) {
    for (int i = 0; i < 3; ++i) {
      const long si = g.stride(i);
      const double* ui = u[i];
      for (int j = 0; j < 3; ++j) {
        double v;
        if (i == j) {
          v = (ui[c + si] - ui[c]) * ih;
        } else {
          const long sj = g.stride(j);
          const double up = 0.5 * (ui[c + sj] + ui[c + sj + si]), dn = 0.5 * (ui[c - sj] + ui[c - sj + si]);
          v = 0.5 * (up - dn) * ih;
        }
        grad_[static_cast<std::size_t>(3 * i + j)][static_cast<std::size_t>(c)] = v;
      }
    }
  });
}

void TurbulenceModule::mark_impeller_walls(const State& state) {
  // A fluid cell with a forced face is a wall cell on that side: the blade is a thin wall
  // moving with omega x r (as a thin baffle, the fluid's operator keeps its own viscosity
  // there; the wall function sets the production and epsilon of the cell).
  const Grid& g = state.grid;
  const double* forced[3] = {state.fields.get(impeller_face_name(0)).data(), state.fields.get(impeller_face_name(1)).data(),
                             state.fields.get(impeller_face_name(2)).data()};
  long count = 0;
#pragma omp parallel for collapse(2) reduction(+ : count)
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const std::size_t u = static_cast<std::size_t>(c);
        std::uint8_t bits = 0;
        if (walls_.fluid[u])
          for (int d = 0; d < 3; ++d)
            for (int hi = 0; hi < 2; ++hi) {
              const std::uint8_t bit = static_cast<std::uint8_t>(1u << (2 * d + hi));
              if (!(fixed_walls_[u] & bit) && forced[d][c + hi * g.stride(d)] > 0.5) bits |= bit;
            }
        impeller_walls_[u] = bits;
        walls_.walls[u] = fixed_walls_[u] | bits;
        count += bits != 0;
      }
  impeller_wall_cells_ = count;
}

void TurbulenceModule::wall_gradients(const State& state) {
  // In a wall cell the velocity gradient normal to the wall is the one whose stress
  // (nu + nu_t) dU/dn is the wall-function shear: dU/dn = (mu_w / rho) U_t / (y_p (nu + nu_t)).
  // The eddy viscosity here is the one of the step's start.
  const Grid& g = state.grid;
  const double yp = 0.5 * g.h();
  const double* u[3] = {state.fields.get("u_x").data(), state.fields.get("u_y").data(), state.fields.get("u_z").data()};
  const bool rsm = model_ == TurbulenceModel::rsm;
  const double* kf = rsm ? nullptr : state.fields.get(kK).data();
  const double* R[3] = {nullptr, nullptr, nullptr};
  if (rsm)
    for (int c = 0; c < 3; ++c) R[c] = state.fields.get(stress_name(c)).data();
  const double* blade_u[2] = {impeller_ ? state.fields.get(impeller_velocity_name(0)).data() : nullptr,
                              impeller_ ? state.fields.get(impeller_velocity_name(1)).data() : nullptr};
  for_cells(g, [&](long c) {
    const std::uint8_t w = walls_.walls[static_cast<std::size_t>(c)];
    if (!w) return;
    const double k = rsm ? 0.5 * (R[0][c] + R[1][c] + R[2][c]) : kf[c];
    const double nu = nu_[static_cast<std::size_t>(c)];
    const double nu_w = C_.wall_viscosity(k, nu, yp);
    const double slope = nu_w / (yp * (nu + nut_[static_cast<std::size_t>(c)]));  // dU/dn per unit U_t
    double g0[9];  // the resolved gradient: a corner cell's second wall reads it unchanged
    for (int m = 0; m < 9; ++m) g0[m] = grad_[static_cast<std::size_t>(m)][static_cast<std::size_t>(c)];
    for (int d = 0; d < 3; ++d) {
      const bool lo = (w >> (2 * d)) & 1u, hi = (w >> (2 * d + 1)) & 1u;
      if (lo == hi) continue;  // no wall along d, or walls on both sides (a one-cell gap)
      const double n_d = lo ? 1.0 : -1.0;  // wall normal into the fluid along d
      const long beyond = lo ? c - g.stride(d) : c + g.stride(d);
      for (int i = 0; i < 3; ++i) {
        if (i == d) continue;
        const long si = g.stride(i);
        double ui = 0.5 * (u[i][c] + u[i][c + si]);
        // relative to the wall: the solid beyond moves with its faces' velocity (zero, or
        // omega x r for a turning vessel); a thin baffle stands still
        const bool box = walls_.is_box_wall(c, d, hi);
        // an impeller's blade moves with omega x r, held on the forced face itself (y_p away)
        const bool blade = (impeller_walls_[static_cast<std::size_t>(c)] >> (2 * d + (hi ? 1 : 0))) & 1u;
        if (blade) {
          if (i < 2) ui -= 0.5 * (blade_u[i][c] + blade_u[i][beyond]);
        } else if (!box && !walls_.fluid[static_cast<std::size_t>(beyond)]) {
          ui -= 0.5 * (u[i][beyond] + u[i][beyond + si]);
        }
        // The shear the fluid's operator applies on the wall edge is mu_edge (du_i/dx_d +
        // du_d/dx_i): it vanishes where the liquid turns rigidly with a turning wall, though
        // u_i differs across the edge by omega times the distance. The wall function acts
        // on that strain, so the slip it sees is u_i - u_i,wall + n_d dist du_d/dx_i (dist:
        // cell to where the wall's velocity is held, y_p for a box side, 2 y_p for a solid
        // cell), and the wall-normal derivative is what leaves du_d/dx_i over.
        const double g_di = g0[3 * d + i];
        const double slip = ui + n_d * (box || blade ? yp : 2.0 * yp) * g_di;
        grad_[static_cast<std::size_t>(3 * i + d)][static_cast<std::size_t>(c)] = n_d * slope * slip - g_di;
      }
    }
  });
}

void TurbulenceModule::advance(State& state, double dt) {
  mixture(state);
  velocity_gradient(state);
  step_ = {};
  if (model_ == TurbulenceModel::wale) {
    update_viscosity(state);
    publish(state);
    return;
  }
  if (impeller_) mark_impeller_walls(state);
  if (wall_functions_) wall_gradients(state);
  if (model_ == TurbulenceModel::k_epsilon) advance_k_epsilon(state, dt);
  else advance_rsm(state, dt);
  update_viscosity(state);
  publish(state);
  check_limiters(state);
}

namespace {
// S:S and the largest eigenvalue bound of the strain rate from the gradient at c
inline void strain(const std::array<std::vector<double>, 9>& G, long c, double S[3][3]) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) S[i][j] = 0.5 * (G[static_cast<std::size_t>(3 * i + j)][static_cast<std::size_t>(c)] + G[static_cast<std::size_t>(3 * j + i)][static_cast<std::size_t>(c)]);
}
inline double contract(const double A[3][3], const double B[3][3]) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += A[i][j] * B[i][j];
  return s;
}
}  // namespace

void TurbulenceModule::advance_k_epsilon(State& state, double dt) {
  const Grid& g = state.grid;
  auto& k = state.fields.get(kK);
  auto& e = state.fields.get(kEps);
  const double yp = 0.5 * g.h();
  // production P = 2 nu_t S:S with the step-start eddy viscosity (wall cells: their
  // wall gradient), held through the sub-steps
  std::vector<double>& production = production_;
  for_cells(g, [&](long c) {
    if (!walls_.fluid[static_cast<std::size_t>(c)]) return;
    double S[3][3];
    strain(grad_, c, S);
    production[static_cast<std::size_t>(c)] = 2.0 * nut_[static_cast<std::size_t>(c)] * contract(S, S);
  });
  TransportInputs in;
  in.grid = &g;
  in.walls = &walls_;
  for (int d = 0; d < 3; ++d) in.u[static_cast<std::size_t>(d)] = state.fields.get(face_velocity_name(d)).data();
  // diffusivities nu + nu_t / sigma for k; epsilon's is smaller (sigma_eps > sigma_k)
  for_cells(g, [&](long c) {
    gamma_[0][static_cast<std::size_t>(c)] = nu_[static_cast<std::size_t>(c)] + nut_[static_cast<std::size_t>(c)] / C_.sigma_k;
  });
  g.fill_ghosts(gamma_[0]);
  in.gamma = {gamma_[0].data(), gamma_[0].data(), gamma_[0].data()};
  const double rate = stable_rate(in);
  const int n = std::max(1, static_cast<int>(std::ceil(dt * rate / 0.9)));
  substeps_ = n;
  const double h = dt / n;
  std::vector<double>& ge = gamma_[1];
  for_cells(g, [&](long c) {
    ge[static_cast<std::size_t>(c)] = nu_[static_cast<std::size_t>(c)] + nut_[static_cast<std::size_t>(c)] / C_.sigma_eps;
  });
  g.fill_ghosts(ge);
  TransportInputs ine = in;
  ine.gamma = {ge.data(), ge.data(), ge.data()};
  long floors = 0, bounds = 0;
  for (int s = 0; s < n; ++s) {
    g.fill_ghosts(k);
    g.fill_ghosts(e);
    transport_cells(in, k, h, k_tmp_);
    transport_cells(ine, e, h, eps_tmp_);
#pragma omp parallel for collapse(2) reduction(+ : floors, bounds)
    for (int kk = 0; kk < g.nz(); ++kk)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const long c = g.index(i, j, kk);
          const std::size_t u = static_cast<std::size_t>(c);
          if (!walls_.fluid[u]) continue;
          const double k0 = std::max(k[u], kKFloor), e0 = std::max(e[u], kEpsFloor);
          const double rate_ke = e0 / k0;  // epsilon / k of the sub-step start: implicit destruction
          const double P = production[u];
          double k1 = (k_tmp_[u] + h * P) / (1.0 + h * rate_ke);
          double e1 = (eps_tmp_[u] + h * C_.c_eps1 * rate_ke * P) / (1.0 + h * C_.c_eps2 * rate_ke);
          if (wall_functions_ && walls_.walls[u]) {
            // wall cell: epsilon of the log layer at the scalable y*, or of the viscous sublayer
            e1 = C_.wall_epsilon(k1, nu_[u], yp);
          }
          if (!(k1 >= kKFloor)) k1 = kKFloor, ++floors;
          // bounded epsilon: nu_t = C_mu k^2 / eps stays below max_viscosity_ratio nu
          const double e_min = std::max(kEpsFloor, C_.c_mu * k1 * k1 / (max_viscosity_ratio_ * nu_[u]));
          if (!(e1 >= e_min)) e1 = e_min, ++bounds;
          k[u] = k1;
          e[u] = e1;
        }
  }
  step_.k_floor += floors;
  step_.epsilon_bound += bounds;
}

namespace {

// Production P_ij = -(R_ik dU_j/dx_k + R_jk dU_i/dx_k) of the stresses r under the
// velocity gradient G (G[a][b] = dU_a/dx_b), and the rapid pressure-strain
// phi2_ij = -C_2 (P_ij - 2/3 P_k delta_ij) (isotropisation of production); returns P_k.
inline double production_and_rapid_strain(const double r[3][3], const double G[3][3], double c2, double P[3][3],
                                          double phi2[3][3]) {
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      double v = 0.0;
      for (int m = 0; m < 3; ++m) v -= r[a][m] * G[b][m] + r[b][m] * G[a][m];
      P[a][b] = v;
    }
  const double Pk = 0.5 * (P[0][0] + P[1][1] + P[2][2]);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) phi2[a][b] = -c2 * (P[a][b] - (a == b ? 2.0 / 3.0 * Pk : 0.0));
  return Pk;
}

// Wall reflection (Gibson & Launder 1978) about the wall normal nv, damped by
// f = C_l k^(3/2) / (eps d) <= 1: phiw = f (c1w_ek (R_nn delta - 3/2 R_n n - 3/2 n R_n)
// + c2w (phi2_nn delta - 3/2 phi2_n n - 3/2 n phi2_n)), with c1w_ek = C_1w eps / k.
inline void wall_reflection(const double r[3][3], const double phi2[3][3], const double nv[3], double f, double c1w_ek,
                            double c2w, double phiw[3][3]) {
  double rnn = 0.0, pnn = 0.0, rn[3] = {}, pn[3] = {};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      rnn += r[a][b] * nv[a] * nv[b];
      pnn += phi2[a][b] * nv[a] * nv[b];
      rn[a] += r[a][b] * nv[b];
      pn[a] += phi2[a][b] * nv[b];
    }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double d = a == b ? 1.0 : 0.0;
      phiw[a][b] = f * (c1w_ek * (rnn * d - 1.5 * rn[a] * nv[b] - 1.5 * rn[b] * nv[a]) +
                        c2w * (pnn * d - 1.5 * pn[a] * nv[b] - 1.5 * pn[b] * nv[a]));
    }
}

}  // namespace

// The generalised-gradient diffusivity along each face direction d, nu + C_s (k / eps) R_dd
// (the face-normal part of Daly & Harlow's tensor), and C_eps (k / eps) R_dd for epsilon;
// with cross diffusion also the off-diagonal R_xy, R_xz, R_yz, bounded like the diagonal.
void TurbulenceModule::rsm_diffusivities(const Grid& g, const std::array<std::vector<double>*, 6>& R,
                                         const std::vector<double>& e) {
  std::array<std::vector<double>, 3>& ge = gamma_eps_;
  for_cells(g, [&](long c) {
    const std::size_t u = static_cast<std::size_t>(c);
    const double k = std::max(0.5 * ((*R[0])[u] + (*R[1])[u] + (*R[2])[u]), kKFloor);
    const double t = k / std::max(e[u], kEpsFloor);
    for (int d = 0; d < 3; ++d) {
      const double rdd = std::max((*R[static_cast<std::size_t>(d)])[u], 0.0);
      gamma_[static_cast<std::size_t>(d)][u] = nu_[u] + std::min(C_.c_s * t * rdd, max_viscosity_ratio_ * nu_[u]);
      ge[static_cast<std::size_t>(d)][u] = nu_[u] + std::min(C_.c_eps * t * rdd, max_viscosity_ratio_ * nu_[u]);
    }
    if (cross_diffusion_)
      for (int q = 0; q < 3; ++q) {
        // R_xy, R_xz, R_yz, bounded like the diagonal
        const double rdl = (*R[static_cast<std::size_t>(3 + q)])[u], cap = max_viscosity_ratio_ * nu_[u];
        cross_r_[static_cast<std::size_t>(q)][u] = std::clamp(C_.c_s * t * rdl, -cap, cap);
        cross_eps_[static_cast<std::size_t>(q)][u] = std::clamp(C_.c_eps * t * rdl, -cap, cap);
      }
  });
  for (int d = 0; d < 3; ++d) {
    g.fill_ghosts(gamma_[static_cast<std::size_t>(d)]);
    g.fill_ghosts(ge[static_cast<std::size_t>(d)]);
    if (cross_diffusion_) {
      g.fill_ghosts(cross_r_[static_cast<std::size_t>(d)]);
      g.fill_ghosts(cross_eps_[static_cast<std::size_t>(d)]);
    }
  }
}

void TurbulenceModule::advance_rsm(State& state, double dt) {
  const Grid& g = state.grid;
  std::array<std::vector<double>*, 6> R;
  for (int c = 0; c < 6; ++c) R[static_cast<std::size_t>(c)] = &state.fields.get(stress_name(c));
  auto& e = state.fields.get(kEps);
  const double yp = 0.5 * g.h();
  const double cmu34 = std::pow(C_.c_mu, 0.75);
  const double c_l = cmu34 / C_.kappa;  // wall-reflection length: f = C_l k^(3/2) / (eps d) is 1 in the log layer
  TransportInputs in;
  in.grid = &g;
  in.walls = &walls_;
  for (int d = 0; d < 3; ++d) in.u[static_cast<std::size_t>(d)] = state.fields.get(face_velocity_name(d)).data();
  rsm_diffusivities(g, R, e);
  std::array<std::vector<double>, 3>& ge = gamma_eps_;
  in.gamma = {gamma_[0].data(), gamma_[1].data(), gamma_[2].data()};
  TransportInputs ine = in;
  ine.gamma = {ge[0].data(), ge[1].data(), ge[2].data()};
  if (cross_diffusion_) {
    in.gamma_cross = {cross_r_[0].data(), cross_r_[1].data(), cross_r_[2].data()};
    ine.gamma_cross = {cross_eps_[0].data(), cross_eps_[1].data(), cross_eps_[2].data()};
    in.cross_work = ine.cross_work = &cross_grad_;
  }
  const double rate = std::max(stable_rate(in), stable_rate(ine));
  const int n = std::max(1, static_cast<int>(std::ceil(dt * rate / 0.9)));
  substeps_ = n;
  const double h = dt / n;
  long floors = 0, bounds = 0, clipped = 0;
  for (int s = 0; s < n; ++s) {
    for (int c = 0; c < 6; ++c) {
      g.fill_ghosts(*R[static_cast<std::size_t>(c)]);
      transport_cells(in, *R[static_cast<std::size_t>(c)], h, r_tmp_[static_cast<std::size_t>(c)]);
    }
    g.fill_ghosts(e);
    transport_cells(ine, e, h, eps_tmp_);
#pragma omp parallel for collapse(2) reduction(+ : floors, bounds, clipped)
    for (int kk = 0; kk < g.nz(); ++kk)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const long c = g.index(i, j, kk);
          const std::size_t u = static_cast<std::size_t>(c);
          if (!walls_.fluid[u]) continue;
          double r[3][3];
          for (int m = 0; m < 6; ++m) r[kI[m]][kJ[m]] = r[kJ[m]][kI[m]] = (*R[static_cast<std::size_t>(m)])[u];
          const double k0 = std::max(0.5 * (r[0][0] + r[1][1] + r[2][2]), kKFloor);
          const double e0 = std::max(e[u], kEpsFloor);
          const double ek = e0 / k0;
          double G[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) G[a][b] = grad_[static_cast<std::size_t>(3 * a + b)][u];
          double P[3][3], phi2[3][3];
          const double Pk = production_and_rapid_strain(r, G, C_.c2, P, phi2);
          // wall reflection (Gibson & Launder 1978), damped by f = C_l k^(3/2) / (eps d) <= 1
          double phiw[3][3] = {};
          const double dwall = walls_.wall_distance[u];
          if (dwall < 1e30) {
            const double f = std::min(1.0, c_l * std::pow(k0, 1.5) / (e0 * std::max(dwall, 1e-30)));
            const double nv[3] = {walls_.wall_normal[0][u], walls_.wall_normal[1][u], walls_.wall_normal[2][u]};
            wall_reflection(r, phi2, nv, f, C_.c1_wall * ek, C_.c2_wall, phiw);
          }
          // R' (1 + dt C1 eps/k) = R* + dt (P + phi2 + phiw + 2/3 (C1 - 1) eps delta): the slow
          // pressure-strain and the dissipation together are -C1 eps/k R + 2/3 (C1 - 1) eps delta
          SymmetricTensor out;
          for (int m = 0; m < 6; ++m) {
            const int a = kI[m], b = kJ[m];
            const double src = P[a][b] + phi2[a][b] + phiw[a][b] + (a == b ? 2.0 / 3.0 * (C_.c1 - 1.0) * e0 : 0.0);
            out[static_cast<std::size_t>(m)] = (r_tmp_[static_cast<std::size_t>(m)][u] + h * src) / (1.0 + h * C_.c1 * ek);
          }
          // epsilon: C_eps1 P eps/k explicit where P > 0, implicit where negative
          const double gain = Pk > 0.0 ? h * C_.c_eps1 * ek * Pk : 0.0;
          const double loss = h * (C_.c_eps2 * ek + (Pk < 0.0 ? C_.c_eps1 * (-Pk) / k0 : 0.0));
          double e1 = (eps_tmp_[u] + gain) / (1.0 + loss);
          if (make_realizable(out, kKFloor)) ++clipped;
          const double k1 = 0.5 * (out[0] + out[1] + out[2]);
          if (!(k1 > 1.5 * kKFloor)) ++floors;
          if (wall_functions_ && walls_.walls[u]) {
            e1 = C_.wall_epsilon(k1, nu_[u], yp);
          }
          const double e_min = std::max(kEpsFloor, C_.c_mu * k1 * k1 / (max_viscosity_ratio_ * nu_[u]));
          if (!(e1 >= e_min)) e1 = e_min, ++bounds;
          for (int m = 0; m < 6; ++m) (*R[static_cast<std::size_t>(m)])[u] = out[static_cast<std::size_t>(m)];
          e[u] = e1;
        }
  }
  step_.k_floor += floors;
  step_.epsilon_bound += bounds;
  step_.realizability += clipped;
}

void TurbulenceModule::update_viscosity(State& state) {
  const Grid& g = state.grid;
  long capped = 0, limited = 0;
  const bool rsm = model_ == TurbulenceModel::rsm;
  const double* kf = model_ == TurbulenceModel::k_epsilon ? state.fields.get(kK).data() : nullptr;
  const double* ef = (model_ == TurbulenceModel::k_epsilon || rsm) ? state.fields.get(kEps).data() : nullptr;
  const double* R[3] = {nullptr, nullptr, nullptr};
  if (rsm)
    for (int c = 0; c < 3; ++c) R[c] = state.fields.get(stress_name(c)).data();
  const double cw2 = C_.c_w * C_.c_w * g.h() * g.h();
#pragma omp parallel for collapse(2) reduction(+ : capped, limited)
  for (int kk = 0; kk < g.nz(); ++kk)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, kk);
        const std::size_t u = static_cast<std::size_t>(c);
        if (!walls_.fluid[u]) {
          nut_[u] = 0.0;
          continue;
        }
        double S[3][3];
        strain(grad_, c, S);
        const double ss = contract(S, S);
        double nut;
        if (model_ == TurbulenceModel::wale) {
          // S^d = sym(G G) - 1/3 tr(G G) I
          double G2[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
              double v = 0.0;
              for (int m = 0; m < 3; ++m) v += grad_[static_cast<std::size_t>(3 * a + m)][u] * grad_[static_cast<std::size_t>(3 * m + b)][u];
              G2[a][b] = v;
            }
          const double tr = G2[0][0] + G2[1][1] + G2[2][2];
          double Sd[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) Sd[a][b] = 0.5 * (G2[a][b] + G2[b][a]) - (a == b ? tr / 3.0 : 0.0);
          const double sdsd = contract(Sd, Sd);
          const double den = std::pow(ss, 2.5) + std::pow(sdsd, 1.25);
          nut = den > 0.0 ? cw2 * std::pow(sdsd, 1.5) / den : 0.0;
        } else {
          const double k = rsm ? 0.5 * (R[0][c] + R[1][c] + R[2][c]) : kf[c];
          nut = C_.c_mu * k * k / std::max(ef[c], kEpsFloor);
          if (!rsm && realizability_limiter_ && ss > 0.0) {
            // 2/3 k - 2 nu_t lambda_max(S) >= 0, with lambda_max <= sqrt(2/3 S:S) for a traceless S
            const double cap = k / (3.0 * std::sqrt(2.0 / 3.0 * ss));
            if (nut > cap) nut = cap, ++limited;
          }
        }
        const double cap = max_viscosity_ratio_ * nu_[u];
        if (nut > cap) nut = cap, ++capped;
        nut_[u] = nut;
      }
  step_.viscosity_cap += capped;
  step_.realizability += limited;
}

void TurbulenceModule::publish(State& state) {
  // the fluid's eddy viscosity: rho nu_t in the fluid cells; the cells beyond a wall
  // carry what makes the wall edge's mean the wall-function viscosity
  const Grid& g = state.grid;
  auto& mt = state.fields.get(kNut);
  std::fill(mt.begin(), mt.end(), 0.0);
  for_cells(g, [&](long c) { mt[static_cast<std::size_t>(c)] = rho_[static_cast<std::size_t>(c)] * nut_[static_cast<std::size_t>(c)]; });
  g.fill_ghosts(mt);
  // outside cells: zero unless a wall function sets them (the fluid cells' mirror in the
  // ghosts of a no-slip side would double the eddy viscosity at the wall)
  for (int d = 0; d < 3; ++d) {
    if (g.boundary(d) == BoundaryKind::periodic) continue;
    for (int k = -1; k <= g.nz(); ++k)
      for (int j = -1; j <= g.ny(); ++j)
        for (int i = -1; i <= g.nx(); ++i) {
          const int ijk[3] = {i, j, k};
          if (ijk[d] >= 0 && ijk[d] < g.n(d)) continue;
          mt[static_cast<std::size_t>(g.index(i, j, k))] = 0.0;
        }
  }
  const bool transported = model_ == TurbulenceModel::k_epsilon || model_ == TurbulenceModel::rsm;
  const bool rsm = model_ == TurbulenceModel::rsm;
  const double* kf = model_ == TurbulenceModel::k_epsilon ? state.fields.get(kK).data() : nullptr;
  const double* R[3] = {nullptr, nullptr, nullptr};
  if (rsm)
    for (int c = 0; c < 3; ++c) R[c] = state.fields.get(stress_name(c)).data();
  const double yp = 0.5 * g.h();
  if (transported && wall_functions_) {
    const auto& alpha = state.fields.get("alpha");
    // serial: an outside cell may border several wall cells (their demands are averaged)
    std::vector<double> demand(g.padded_size(), 0.0), count(g.padded_size(), 0.0);
    for (int k = 0; k < g.nz(); ++k)
      for (int j = 0; j < g.ny(); ++j)
        for (int i = 0; i < g.nx(); ++i) {
          const long c = g.index(i, j, k);
          const std::uint8_t w = walls_.walls[static_cast<std::size_t>(c)];
          if (!w) continue;
          const std::size_t u = static_cast<std::size_t>(c);
          const double kc = rsm ? 0.5 * (R[0][c] + R[1][c] + R[2][c]) : kf[c];
          const double mu_lam = rho_[u] * nu_[u];
          const double mu_w = rho_[u] * C_.wall_viscosity(kc, nu_[u], yp);
          for (int d = 0; d < 3; ++d)
            for (int hi = 0; hi < 2; ++hi) {
              if (!((w >> (2 * d + hi)) & 1u)) continue;
              const long o = hi ? c + g.stride(d) : c - g.stride(d);
              const std::size_t ou = static_cast<std::size_t>(o);
              const bool box = walls_.is_box_wall(c, d, hi);
              if (!box && walls_.fluid[ou]) continue;  // a thin baffle: fluid on both sides
              // the box's ghost velocity is the mirror (-u): its edge gradient is U / y_p; a
              // closed geometry face holds the wall's velocity one cell away: U / (2 y_p)
              const double factor = box ? 1.0 : 2.0;
              const double mu_lam_o = props_.mu(std::clamp(alpha[ou], 0.0, 1.0));
              demand[ou] += 2.0 * factor * mu_w - mu_lam - mt[u] - mu_lam_o;
              count[ou] += 1.0;
            }
        }
    for (std::size_t o = 0; o < demand.size(); ++o)
      if (count[o] > 0.0) mt[o] = demand[o] / count[o];
  }
  wrap_periodic(g, mt);
  if (!rsm) return;
  // explicit stress of the RSM per unit mass: -(R - 2/3 k I) - 2 nu_t S, the eddy-viscosity
  // part being what the fluid's operator adds back with turbulent_viscosity
  const double* Rf[6];
  for (int c = 0; c < 6; ++c) Rf[c] = state.fields.get(stress_name(c)).data();
  double* T[6];
  for (int m = 0; m < 6; ++m) {
    auto& t = state.fields.get(TwoPhaseFlow::turbulent_stress_name(kI[m], kJ[m]));
    std::fill(t.begin(), t.end(), 0.0);
    T[m] = t.data();
  }
  for_cells(g, [&](long c) {
    const std::size_t u = static_cast<std::size_t>(c);
    if (!walls_.fluid[u]) return;
    double S[3][3];
    strain(grad_, c, S);
    const double k = 0.5 * (Rf[0][c] + Rf[1][c] + Rf[2][c]);
    for (int m = 0; m < 6; ++m) {
      const int a = kI[m], b = kJ[m];
      T[m][c] = -(Rf[m][c] - (a == b ? 2.0 / 3.0 * k : 0.0)) - 2.0 * nut_[u] * S[a][b];
    }
  });
  // the ghosts only matter across periodic and open sides: the fluid zeroes the stress
  // on every wall edge (turbulent_stress_edge_*), whose shear is the wall function's
  for (int m = 0; m < 6; ++m) {
    auto& t = state.fields.get(TwoPhaseFlow::turbulent_stress_name(kI[m], kJ[m]));
    g.fill_ghosts(t);
    wrap_periodic(g, t);
  }
}

void TurbulenceModule::check_limiters(const State& state) {
  totals_.k_floor += step_.k_floor;
  totals_.epsilon_bound += step_.epsilon_bound;
  totals_.realizability += step_.realizability;
  totals_.viscosity_cap += step_.viscosity_cap;
  const long most = std::max({step_.epsilon_bound, step_.realizability, step_.viscosity_cap});
  if (fluid_cells_ > 0 && static_cast<double>(most) > warn_fraction_ * static_cast<double>(fluid_cells_ * std::max(1, substeps_))) ++frequent_steps_;
  else frequent_steps_ = 0;
  if (frequent_steps_ >= 10 && (warned_at_step_ < 0 || state.step - warned_at_step_ >= 1000)) {
    warned_at_step_ = state.step;
    std::cerr << "[turbulence] warning: limiters acted in more than " << 100.0 * warn_fraction_
              << " % of the fluid cells for 10 steps running (step " << state.step << ", t = " << state.time
              << " s: epsilon bound " << step_.epsilon_bound << ", realisability " << step_.realizability
              << ", viscosity cap " << step_.viscosity_cap << " cell updates); the grid or the step may be too coarse "
                 "for the flow, or the initial turbulence too far from it\n";
  }
}

void TurbulenceModule::diagnostics(const State& state, Diagnostics& out) const {
  const Grid& g = state.grid;
  double nut_ratio = 0.0, kmax = 0.0;
  const bool rsm = model_ == TurbulenceModel::rsm;
  const double* kf = model_ == TurbulenceModel::k_epsilon ? state.fields.get(kK).data() : nullptr;
  const double* R[3] = {nullptr, nullptr, nullptr};
  if (rsm)
    for (int c = 0; c < 3; ++c) R[c] = state.fields.get(stress_name(c)).data();
  for (int k = 0; k < g.nz(); ++k)
    for (int j = 0; j < g.ny(); ++j)
      for (int i = 0; i < g.nx(); ++i) {
        const long c = g.index(i, j, k);
        const std::size_t u = static_cast<std::size_t>(c);
        if (!walls_.fluid[u]) continue;
        nut_ratio = std::max(nut_ratio, nut_[u] / nu_[u]);
        if (kf) kmax = std::max(kmax, kf[c]);
        if (rsm) kmax = std::max(kmax, 0.5 * (R[0][c] + R[1][c] + R[2][c]));
      }
  out.emplace_back("eddy_viscosity_ratio_max", nut_ratio);
  if (impeller_) out.emplace_back("impeller_wall_cells", static_cast<double>(impeller_wall_cells_));
  if (model_ == TurbulenceModel::wale) return;
  out.emplace_back("turbulent_kinetic_energy_max", kmax);
  out.emplace_back("turbulence_substeps", substeps_);
  out.emplace_back("limiter_k_floor", static_cast<double>(step_.k_floor));
  out.emplace_back("limiter_epsilon_bound", static_cast<double>(step_.epsilon_bound));
  out.emplace_back("limiter_realizability", static_cast<double>(step_.realizability));
  out.emplace_back("limiter_viscosity_cap", static_cast<double>(step_.viscosity_cap));
}

}  // namespace demvof
