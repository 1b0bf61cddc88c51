// The standard k-epsilon model (Launder & Spalding 1974): k and epsilon transported with
// the eddy viscosity nu_t = C_mu k^2 / epsilon; docs/theory.md, "Turbulence".
#include <algorithm>
#include <cmath>

#include "fluid/two_phase_flow.hpp"
#include "turbulence/cell_transport.hpp"
#include "turbulence/closure.hpp"
#include "turbulence/closure_support.hpp"

namespace demvof {

namespace {

using namespace turbulence;

class KEpsilonClosure : public TurbulenceClosure {
 public:
  KEpsilonClosure(const CaseParameters& p, const TurbulenceConstants& C)
      : C_(C), realizability_limiter_(p.boolean("turbulence.realizability_limiter")) {}

  std::string description() const override { return "standard k-epsilon"; }
  std::string options() const override { return realizability_limiter_ ? ", realisability limiter" : ""; }
  bool transported() const override { return true; }

  void add_fields(State& state) override {
    state.fields.add(state.grid, kK, FieldLocation::cell, true);
    state.fields.add(state.grid, kEps, FieldLocation::cell, true);
  }
  void make_work_arrays(const Grid& g) override {
    production_ = k_tmp_ = eps_tmp_ = g.make_field(0.0);
    for (auto& a : gamma_) a = g.make_field(0.0);
  }
  void add_outputs(State& state) override {
    state.outputs.push_back({kEps, 1, [&state](std::vector<double>& out) { out = interior_copy(state.grid, state.fields.get(kEps)); }});
    state.outputs.push_back({kK, 1, [&state](std::vector<double>& out) { out = interior_copy(state.grid, state.fields.get(kK)); }});
  }
  void initialize(State& state, double k0, double e0) override {
    auto& k = state.fields.get(kK);
    std::fill(k.begin(), k.end(), k0);
    auto& e = state.fields.get(kEps);
    std::fill(e.begin(), e.end(), e0);
  }
  KineticEnergyView kinetic_energy(const State& state) const override {
    KineticEnergyView v;
    v.k = state.fields.get(kK).data();
    return v;
  }
  void transport(State& state, ClosureContext& ctx, double dt) override;
  void eddy_viscosity(const State& state, ClosureContext& ctx) override;

 private:
  TurbulenceConstants C_;
  bool realizability_limiter_;
  std::vector<double> production_, k_tmp_, eps_tmp_;  // P of the step; the transported k and epsilon
  std::array<std::vector<double>, 3> gamma_;          // diffusivities of k and epsilon
};

void KEpsilonClosure::transport(State& state, ClosureContext& ctx, double dt) {
  const Grid& g = state.grid;
  auto& k = state.fields.get(kK);
  auto& e = state.fields.get(kEps);
  const WallLayout& walls = ctx.walls;
  const std::vector<double>& nu = ctx.nu;
  const std::vector<double>& nut = ctx.nut;
  const double yp = 0.5 * g.h();
  // production P = 2 nu_t S:S with the step-start eddy viscosity (wall cells: their
  // wall gradient), held through the sub-steps
  std::vector<double>& production = production_;
  for_cells(g, [&](long c) {
    if (!walls.fluid[static_cast<std::size_t>(c)]) return;
    double S[3][3];
    strain(ctx.grad, c, S);
    production[static_cast<std::size_t>(c)] = 2.0 * nut[static_cast<std::size_t>(c)] * contract(S, S);
  });
  TransportInputs in;
  in.grid = &g;
  in.walls = &walls;
  for (int d = 0; d < 3; ++d) in.u[static_cast<std::size_t>(d)] = state.fields.get(face_velocity_name(d)).data();
  // diffusivities nu + nu_t / sigma for k; epsilon's is smaller (sigma_eps > sigma_k)
  for_cells(g, [&](long c) {
    gamma_[0][static_cast<std::size_t>(c)] = nu[static_cast<std::size_t>(c)] + nut[static_cast<std::size_t>(c)] / C_.sigma_k;
  });
  g.fill_ghosts(gamma_[0]);
  in.gamma = {gamma_[0].data(), gamma_[0].data(), gamma_[0].data()};
  const double rate = stable_rate(in);
  const int n = std::max(1, static_cast<int>(std::ceil(dt * rate / 0.9)));
  ctx.substeps = n;
  const double h = dt / n;
  std::vector<double>& ge = gamma_[1];
  for_cells(g, [&](long c) {
    ge[static_cast<std::size_t>(c)] = nu[static_cast<std::size_t>(c)] + nut[static_cast<std::size_t>(c)] / C_.sigma_eps;
  });
  g.fill_ghosts(ge);
  TransportInputs ine = in;
  ine.gamma = {ge.data(), ge.data(), ge.data()};
  const bool wall_functions = ctx.wall_functions;
  const double max_viscosity_ratio = ctx.max_viscosity_ratio;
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
          if (!walls.fluid[u]) continue;
          const double k0 = std::max(k[u], kKFloor), e0 = std::max(e[u], kEpsFloor);
          const double rate_ke = e0 / k0;  // epsilon / k of the sub-step start: implicit destruction
          const double P = production[u];
          double k1 = (k_tmp_[u] + h * P) / (1.0 + h * rate_ke);
          double e1 = (eps_tmp_[u] + h * C_.c_eps1 * rate_ke * P) / (1.0 + h * C_.c_eps2 * rate_ke);
          if (wall_functions && walls.walls[u]) {
            // wall cell: epsilon of the log layer at the scalable y*, or of the viscous sublayer
            e1 = C_.wall_epsilon(k1, nu[u], yp);
          }
          if (!(k1 >= kKFloor)) k1 = kKFloor, ++floors;
          // bounded epsilon: nu_t = C_mu k^2 / eps stays below max_viscosity_ratio nu
          const double e_min = std::max(kEpsFloor, C_.c_mu * k1 * k1 / (max_viscosity_ratio * nu[u]));
          if (!(e1 >= e_min)) e1 = e_min, ++bounds;
          k[u] = k1;
          e[u] = e1;
        }
  }
  ctx.step.k_floor += floors;
  ctx.step.epsilon_bound += bounds;
}

void KEpsilonClosure::eddy_viscosity(const State& state, ClosureContext& ctx) {
  const double* kf = state.fields.get(kK).data();
  const double* ef = state.fields.get(kEps).data();
  const bool limiter = realizability_limiter_;
  const double c_mu = C_.c_mu;
  fill_eddy_viscosity(state.grid, ctx.walls.fluid, ctx.nu, ctx.max_viscosity_ratio, ctx.grad, ctx.nut, ctx.step.viscosity_cap,
                      ctx.step.realizability, [&](long c, std::size_t, auto&, double ss, bool& limited) {
                        const double k = kf[c];
                        double nut = c_mu * k * k / std::max(ef[c], kEpsFloor);
                        if (limiter && ss > 0.0) {
                          // 2/3 k - 2 nu_t lambda_max(S) >= 0, with lambda_max <= sqrt(2/3 S:S) for a traceless S
                          const double cap = k / (3.0 * std::sqrt(2.0 / 3.0 * ss));
                          if (nut > cap) nut = cap, limited = true;
                        }
                        return nut;
                      });
}

}  // namespace

std::unique_ptr<TurbulenceClosure> make_k_epsilon_closure(const CaseParameters& p, const TurbulenceConstants& C) {
  return std::make_unique<KEpsilonClosure>(p, C);
}

}  // namespace demvof
