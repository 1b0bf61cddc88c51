// The Reynolds-stress model: the six stresses R_ij = <u_i' u_j'> and epsilon, linear
// pressure-strain (Launder, Reece & Rodi 1975, "LRR-IP") with the wall reflection of
// Gibson & Launder (1978), generalised-gradient diffusion (Daly & Harlow 1970); the stress
// enters the momentum equation explicitly, stabilised by an eddy viscosity that is added
// and taken out again. docs/theory.md, "Turbulence".
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fluid/two_phase_flow.hpp"
#include "turbulence/cell_transport.hpp"
#include "turbulence/closure.hpp"
#include "turbulence/closure_support.hpp"
#include "turbulence/realizability.hpp"

namespace demvof {

namespace {

using namespace turbulence;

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

class RsmClosure : public TurbulenceClosure {
 public:
  RsmClosure(const CaseParameters& p, const TurbulenceConstants& C)
      : C_(C), cross_diffusion_(p.boolean("turbulence.cross_diffusion")) {}

  std::string description() const override {
    std::ostringstream s;
    s << "Reynolds-stress model (LRR-IP + Gibson-Launder wall reflection, GGD diffusion"
      << (cross_diffusion_ ? "" : " without cross terms") << ")";
    return s.str();
  }
  bool transported() const override { return true; }

  void add_fields(State& state) override {
    for (int c = 0; c < 6; ++c) state.fields.add(state.grid, stress_name(c), FieldLocation::cell, true);
    state.fields.add(state.grid, kEps, FieldLocation::cell, true);
  }
  // checkpointed with nu_t: a restart continues from what the fluid reads of the RSM
  // instead of recomputing it from the restored state
  void add_published_fields(State& state) override {
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) state.fields.add(state.grid, TwoPhaseFlow::turbulent_stress_name(i, j), FieldLocation::cell, true);
  }
  void make_work_arrays(const Grid& g) override {
    eps_tmp_ = g.make_field(0.0);
    for (auto& a : gamma_) a = g.make_field(0.0);
    for (auto& a : gamma_eps_) a = g.make_field(0.0);
    if (cross_diffusion_)
      for (int p = 0; p < 3; ++p) cross_r_[static_cast<std::size_t>(p)] = cross_eps_[static_cast<std::size_t>(p)] = g.make_field(0.0);
    for (auto& a : r_tmp_) a = g.make_field(0.0);
  }
  void add_outputs(State& state) override {
    state.outputs.push_back({kEps, 1, [&state](std::vector<double>& out) { out = interior_copy(state.grid, state.fields.get(kEps)); }});
    state.outputs.push_back({kK, 1, [&state](std::vector<double>& out) {
                               const auto xx = interior_copy(state.grid, state.fields.get(stress_name(0)));
                               const auto yy = interior_copy(state.grid, state.fields.get(stress_name(1)));
                               const auto zz = interior_copy(state.grid, state.fields.get(stress_name(2)));
                               out.resize(xx.size());
                               for (std::size_t m = 0; m < xx.size(); ++m) out[m] = 0.5 * (xx[m] + yy[m] + zz[m]);
                             }});
    for (int c = 0; c < 6; ++c)
      state.outputs.push_back({stress_name(c), 1, [&state, c](std::vector<double>& out) {
                                 out = interior_copy(state.grid, state.fields.get(stress_name(c)));
                               }});
  }
  void initialize(State& state, double k0, double e0) override {
    for (int c = 0; c < 6; ++c) {
      auto& r = state.fields.get(stress_name(c));
      std::fill(r.begin(), r.end(), c < 3 ? 2.0 / 3.0 * k0 : 0.0);
    }
    auto& e = state.fields.get(kEps);
    std::fill(e.begin(), e.end(), e0);
  }
  KineticEnergyView kinetic_energy(const State& state) const override {
    KineticEnergyView v;
    for (int c = 0; c < 3; ++c) v.R[c] = state.fields.get(stress_name(c)).data();
    return v;
  }
  void transport(State& state, ClosureContext& ctx, double dt) override;
  void eddy_viscosity(const State& state, ClosureContext& ctx) override;
  void publish(State& state, const ClosureContext& ctx) const override;

 private:
  void diffusivities(const Grid& g, const ClosureContext& ctx, const std::array<std::vector<double>*, 6>& R,
                     const std::vector<double>& e);
  TurbulenceConstants C_;
  bool cross_diffusion_;
  std::vector<double> eps_tmp_;
  std::array<std::vector<double>, 6> r_tmp_;
  std::array<std::vector<double>, 3> gamma_;                // the stresses' diffusivities along each face direction
  std::array<std::vector<double>, 3> gamma_eps_;            // epsilon's
  std::array<std::vector<double>, 3> cross_r_, cross_eps_;  // Daly & Harlow's off-diagonal diffusivities (xy, xz, yz)
  std::array<std::vector<double>, 3> cross_grad_;           // and the transport's work fields for them
};

void RsmClosure::diffusivities(const Grid& g, const ClosureContext& ctx, const std::array<std::vector<double>*, 6>& R,
                               const std::vector<double>& e) {
  const std::vector<double>& nu = ctx.nu;
  const double max_viscosity_ratio = ctx.max_viscosity_ratio;
  std::array<std::vector<double>, 3>& ge = gamma_eps_;
  for_cells(g, [&](long c) {
    const std::size_t u = static_cast<std::size_t>(c);
    const double k = std::max(0.5 * ((*R[0])[u] + (*R[1])[u] + (*R[2])[u]), kKFloor);
    const double t = k / std::max(e[u], kEpsFloor);
    for (int d = 0; d < 3; ++d) {
      const double rdd = std::max((*R[static_cast<std::size_t>(d)])[u], 0.0);
      gamma_[static_cast<std::size_t>(d)][u] = nu[u] + std::min(C_.c_s * t * rdd, max_viscosity_ratio * nu[u]);
      ge[static_cast<std::size_t>(d)][u] = nu[u] + std::min(C_.c_eps * t * rdd, max_viscosity_ratio * nu[u]);
    }
    if (cross_diffusion_)
      for (int q = 0; q < 3; ++q) {
        // R_xy, R_xz, R_yz, bounded like the diagonal
        const double rdl = (*R[static_cast<std::size_t>(3 + q)])[u], cap = max_viscosity_ratio * nu[u];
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

void RsmClosure::transport(State& state, ClosureContext& ctx, double dt) {
  const Grid& g = state.grid;
  const WallLayout& walls = ctx.walls;
  const std::vector<double>& nu = ctx.nu;
  const std::array<std::vector<double>, 9>& grad = ctx.grad;
  const double max_viscosity_ratio = ctx.max_viscosity_ratio;
  const bool wall_functions = ctx.wall_functions;
  std::array<std::vector<double>*, 6> R;
  for (int c = 0; c < 6; ++c) R[static_cast<std::size_t>(c)] = &state.fields.get(stress_name(c));
  auto& e = state.fields.get(kEps);
  const double yp = 0.5 * g.h();
  const double cmu34 = std::pow(C_.c_mu, 0.75);
  const double c_l = cmu34 / C_.kappa;  // wall-reflection length: f = C_l k^(3/2) / (eps d) is 1 in the log layer
  TransportInputs in;
  in.grid = &g;
  in.walls = &walls;
  for (int d = 0; d < 3; ++d) in.u[static_cast<std::size_t>(d)] = state.fields.get(face_velocity_name(d)).data();
  diffusivities(g, ctx, R, e);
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
  ctx.substeps = n;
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
          if (!walls.fluid[u]) continue;
          double r[3][3];
          for (int m = 0; m < 6; ++m) r[kI[m]][kJ[m]] = r[kJ[m]][kI[m]] = (*R[static_cast<std::size_t>(m)])[u];
          const double k0 = std::max(0.5 * (r[0][0] + r[1][1] + r[2][2]), kKFloor);
          const double e0 = std::max(e[u], kEpsFloor);
          const double ek = e0 / k0;
          double G[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) G[a][b] = grad[static_cast<std::size_t>(3 * a + b)][u];
          double P[3][3], phi2[3][3];
          const double Pk = production_and_rapid_strain(r, G, C_.c2, P, phi2);
          // wall reflection (Gibson & Launder 1978), damped by f = C_l k^(3/2) / (eps d) <= 1
          double phiw[3][3] = {};
          const double dwall = walls.wall_distance[u];
          if (dwall < 1e30) {
            const double f = std::min(1.0, c_l * std::pow(k0, 1.5) / (e0 * std::max(dwall, 1e-30)));
            const double nv[3] = {walls.wall_normal[0][u], walls.wall_normal[1][u], walls.wall_normal[2][u]};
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
          if (wall_functions && walls.walls[u]) {
            e1 = C_.wall_epsilon(k1, nu[u], yp);
          }
          const double e_min = std::max(kEpsFloor, C_.c_mu * k1 * k1 / (max_viscosity_ratio * nu[u]));
          if (!(e1 >= e_min)) e1 = e_min, ++bounds;
          for (int m = 0; m < 6; ++m) (*R[static_cast<std::size_t>(m)])[u] = out[static_cast<std::size_t>(m)];
          e[u] = e1;
        }
  }
  ctx.step.k_floor += floors;
  ctx.step.epsilon_bound += bounds;
  ctx.step.realizability += clipped;
}

void RsmClosure::eddy_viscosity(const State& state, ClosureContext& ctx) {
  const double* R[3];
  for (int c = 0; c < 3; ++c) R[c] = state.fields.get(stress_name(c)).data();
  const double* ef = state.fields.get(kEps).data();
  const double c_mu = C_.c_mu;
  fill_eddy_viscosity(state.grid, ctx.walls.fluid, ctx.nu, ctx.max_viscosity_ratio, ctx.grad, ctx.nut, ctx.step.viscosity_cap,
                      ctx.step.realizability, [&](long c, std::size_t, auto&, double, bool&) {
                        const double k = 0.5 * (R[0][c] + R[1][c] + R[2][c]);
                        return c_mu * k * k / std::max(ef[c], kEpsFloor);
                      });
}

// explicit stress of the RSM per unit mass: -(R - 2/3 k I) - 2 nu_t S, the eddy-viscosity
// part being what the fluid's operator adds back with turbulent_viscosity
void RsmClosure::publish(State& state, const ClosureContext& ctx) const {
  const Grid& g = state.grid;
  const WallLayout& walls = ctx.walls;
  const std::vector<double>& nut = ctx.nut;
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
    if (!walls.fluid[u]) return;
    double S[3][3];
    strain(ctx.grad, c, S);
    const double k = 0.5 * (Rf[0][c] + Rf[1][c] + Rf[2][c]);
    for (int m = 0; m < 6; ++m) {
      const int a = kI[m], b = kJ[m];
      T[m][c] = -(Rf[m][c] - (a == b ? 2.0 / 3.0 * k : 0.0)) - 2.0 * nut[u] * S[a][b];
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

}  // namespace

std::unique_ptr<TurbulenceClosure> make_rsm_closure(const CaseParameters& p, const TurbulenceConstants& C) {
  return std::make_unique<RsmClosure>(p, C);
}

}  // namespace demvof
