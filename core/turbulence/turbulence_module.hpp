#pragma once
// Turbulence closures of the two-phase flow behind one module (docs/theory.md,
// "Turbulence"):
//   laminar    no model (the module is not created);
//   k_epsilon  standard k-epsilon (Launder & Spalding 1974), eddy viscosity;
//   rsm        Reynolds-stress model: the six stresses R_ij = <u_i' u_j'> and epsilon,
//              linear pressure-strain (Launder, Reece & Rodi 1975, "LRR-IP") with the
//              wall reflection of Gibson & Launder 1978, generalised-gradient diffusion
//              (Daly & Harlow 1970); the stress enters the momentum equation explicitly,
//              stabilised by an eddy viscosity that is added and taken out again;
//   wale       LES with the WALE sub-grid viscosity (Nicoud & Ducros 1999).
// All in mixture (VOF) properties. Walls (box sides with no slip, faces the geometry
// closed) get the log-law wall function with a scalable y* (Launder & Spalding 1974;
// the y* >= 11.06 limit of Grotjans & Menter 1998) in the k-epsilon and RSM: the wall
// cell's epsilon is fixed, its velocity gradient normal to the wall is the one whose
// stress is the wall-function shear, and the fluid's wall edges see that shear through
// the eddy viscosity of the ghost or solid cell beyond the wall.
//
// The module advances after the fluid, with the step's end velocity; transport is
// explicit first-order upwind with sub-cycling that keeps it monotone, destruction is
// implicit, and limiters (floors, bounded epsilon, realisability) are counted and
// reported. It publishes "turbulent_viscosity" (Pa s) and, for the RSM,
// "turbulent_stress_ij" (Pa) for the fluid (TwoPhaseFlow).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "case/schema.hpp"
#include "fluid/fluid_boundary.hpp"
#include "fluid/two_phase_flow.hpp"
#include "solver/module.hpp"
#include "turbulence/cell_transport.hpp"
#include "turbulence/wall_layout.hpp"

namespace demvof {

enum class TurbulenceModel { laminar, k_epsilon, rsm, wale };

struct TurbulenceConstants {
  double c_mu = 0.09, c_eps1 = 1.44, c_eps2 = 1.92, sigma_k = 1.0, sigma_eps = 1.3;  // k-epsilon
  double c1 = 1.8, c2 = 0.6, c1_wall = 0.5, c2_wall = 0.3, c_s = 0.22, c_eps = 0.18;  // RSM
  double c_w = 0.325;                                                                 // WALE
  double kappa = 0.41, e_wall = 9.793, y_star_min = 11.06;                           // log law

  /// Kinematic viscosity of the log-law wall shear, tau_w y_p / (rho U_t), for a wall
  /// cell with k at y_p from the wall (never below nu): u* = C_mu^(1/4) k^(1/2),
  /// y* = max(u* y_p / nu, 11.06), kappa u* y_p / ln(E y*).
  double wall_viscosity(double k, double nu, double yp) const {
    const double ustar = std::pow(c_mu, 0.25) * std::sqrt(std::max(k, 0.0));
    const double ystar = std::max(ustar * yp / nu, y_star_min);
    return std::max(nu, kappa * ustar * yp / std::log(e_wall * ystar));
  }
  /// Epsilon of a wall cell: the larger of the log layer's C_mu^(3/4) k^(3/2) / (kappa y_eff),
  /// y_eff = max(y_p, 11.06 nu / u*), and the viscous sublayer's 2 nu k / y_p^2.
  /// Why both: the scalable log-layer value alone falls as k^2 / nu once u* y_p / nu is
  /// below 11 (k / epsilon = 11 kappa nu / (C_mu k), 300 s for k = 8e-6 m^2/s^2 in the
  /// rotating tank), so weak turbulence in a wall cell never decays and any wall shear
  /// amplifies it (the RSM's k grew from 1.5e-6 to 1e-5 there, and to 6 m^2/s^2 within
  /// 0.06 s when the gas was made viscous); near a wall it is viscous dissipation,
  /// epsilon -> 2 nu k / y^2, that kills it. The two meet at y* = (22.12 kappa / C_mu^(1/2))^(1/2) = 5.5.
  double wall_epsilon(double k, double nu, double yp) const {
    const double kk = std::max(k, 0.0);
    const double ustar = std::pow(c_mu, 0.25) * std::sqrt(kk);
    const double yeff = std::max(yp, y_star_min * nu / std::max(ustar, 1e-30));
    return std::max(std::pow(c_mu, 0.75) * std::pow(kk, 1.5) / (kappa * yeff), 2.0 * nu * kk / (yp * yp));
  }
};

class TurbulenceModule : public Module {
 public:
  static void register_keys(Schema& schema);
  explicit TurbulenceModule(const CaseParameters& p);

  std::string name() const override { return "turbulence"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& state) override;
  void prepare(State& state) override;
  void advance(State& state, double dt) override;
  void diagnostics(const State& state, Diagnostics& out) const override;
  CheckpointArrays checkpoint_arrays() const override;
  void restore_arrays(const CheckpointArrays& arrays) override;
  bool accepts_change(const std::string& key) const override { return FluidProperties::owns(key); }
  void apply_change(const std::string& key, double value) override { props_.apply(key, value); }

  static const char* stress_name(int component);  ///< "reynolds_stress_xx", ... (xx yy zz xy xz yz)
  TurbulenceModel model() const { return model_; }
  const WallLayout& walls() const { return walls_; }

  /// Limiter actions summed over the run.
  struct LimiterCounts {
    long k_floor = 0, epsilon_bound = 0, realizability = 0, viscosity_cap = 0;
  };
  const LimiterCounts& limiter_totals() const { return totals_; }

 private:
  void mixture(const State& state);
  void velocity_gradient(const State& state);
  void wall_gradients(const State& state);
  void advance_k_epsilon(State& state, double dt);
  void advance_rsm(State& state, double dt);
  void rsm_diffusivities(const Grid& g, const std::array<std::vector<double>*, 6>& R, const std::vector<double>& e);
  void update_viscosity(State& state);
  void publish(State& state);
  void check_limiters(const State& state);

  TurbulenceModel model_;
  TurbulenceConstants C_;
  FluidProperties props_;
  FluidBoundaries bc_;
  bool wall_functions_, realizability_limiter_, cross_diffusion_;
  double u0_, l0_, max_viscosity_ratio_, warn_fraction_;
  WallLayout walls_;
  long fluid_cells_ = 0;
  // A rotating immersed impeller (its module publishes impeller_face_x|y|z and
  // impeller_velocity_x|y): the cells beside its forced faces are wall cells, found anew
  // each step, their walls' bits on top of the fixed ones.
  bool impeller_ = false;
  bool restored_ = false;  // started from a checkpoint: prepare() keeps what it brought
  std::vector<std::uint8_t> fixed_walls_, impeller_walls_;
  long impeller_wall_cells_ = 0;
  void mark_impeller_walls(const State& state);
  // work arrays (padded)
  std::vector<double> rho_, nu_, nut_, k_tmp_, eps_tmp_;
  std::array<std::vector<double>, 9> grad_;  // du_i/dx_j at cell centres, index 3 i + j
  std::array<std::vector<double>, 6> r_tmp_;
  std::array<std::vector<double>, 3> gamma_;      // diffusivities along each face direction
  std::array<std::vector<double>, 3> gamma_eps_;  // RSM: epsilon's
  std::array<std::vector<double>, 3> cross_r_, cross_eps_;  // RSM: Daly & Harlow's off-diagonal diffusivities (xy, xz, yz)
  std::array<std::vector<double>, 3> cross_grad_;           // and the transport's work fields for them
  std::vector<double> production_;                // k-epsilon: P of the step
  LimiterCounts step_{}, totals_{};
  int substeps_ = 0;
  long warned_at_step_ = -1;
  int frequent_steps_ = 0;
};

}  // namespace demvof
