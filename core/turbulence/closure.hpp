#pragma once
// One turbulence closure (k-epsilon, RSM, WALE) behind the turbulence module: the fields it
// transports, its transport step and its eddy viscosity. The module owns what every
// closure shares (the mixture, the velocity gradient, the walls and their wall functions,
// the published viscosity) and hands it over in a ClosureContext. A closure is chosen once
// per run; its calls are per step, never per cell.
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "case/schema.hpp"
#include "solver/state.hpp"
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

/// Limiter actions (cell updates) of a step or of the run.
struct TurbulenceLimiterCounts {
  long k_floor = 0, epsilon_bound = 0, realizability = 0, viscosity_cap = 0;
};

/// What a closure reads and writes of the module for one call.
struct ClosureContext {
  const TurbulenceConstants& C;
  const WallLayout& walls;
  const std::vector<double>& nu;                    ///< mixture kinematic viscosity
  std::vector<double>& nut;                         ///< kinematic eddy viscosity, per cell
  const std::array<std::vector<double>, 9>& grad;   ///< du_i/dx_j at the cell centres, 3 i + j
  double max_viscosity_ratio;
  bool wall_functions;
  TurbulenceLimiterCounts& step;                    ///< this step's limiter actions
  int& substeps;                                    ///< the transport's sub-steps this step
};

/// The turbulent kinetic energy per cell: the field k, or half the trace of the stresses.
struct KineticEnergyView {
  const double* k = nullptr;
  const double* R[3] = {nullptr, nullptr, nullptr};
  double at(long c) const { return k ? k[c] : 0.5 * (R[0][c] + R[1][c] + R[2][c]); }
};

class TurbulenceClosure {
 public:
  virtual ~TurbulenceClosure() = default;
  /// The closure in words; options() follows the wall functions in the run's header.
  virtual std::string description() const = 0;
  virtual std::string options() const { return ""; }
  /// k and epsilon are transported (k-epsilon, RSM): wall functions, limiters, k reported.
  virtual bool transported() const = 0;
  /// The transported fields (before the module's turbulent_viscosity), then the fields it
  /// publishes for the fluid, then its work arrays and outputs.
  virtual void add_fields(State&) {}
  virtual void add_published_fields(State&) {}
  virtual void make_work_arrays(const Grid&) {}
  virtual void add_outputs(State&) {}
  virtual void initialize(State&, double /*k0*/, double /*e0*/) {}
  /// One step of the transported fields.
  virtual void transport(State&, ClosureContext&, double /*dt*/) {}
  /// The eddy viscosity of every cell into c.nut (capped at max_viscosity_ratio nu).
  virtual void eddy_viscosity(const State& state, ClosureContext& c) = 0;
  virtual KineticEnergyView kinetic_energy(const State&) const { return {}; }
  /// What the closure publishes for the fluid beyond the eddy viscosity (the RSM's stress).
  virtual void publish(State&, const ClosureContext&) const {}
};

/// One closure each (closure_k_epsilon.cpp, closure_rsm.cpp, closure_wale.cpp).
std::unique_ptr<TurbulenceClosure> make_k_epsilon_closure(const CaseParameters& p, const TurbulenceConstants& C);
std::unique_ptr<TurbulenceClosure> make_rsm_closure(const CaseParameters& p, const TurbulenceConstants& C);
std::unique_ptr<TurbulenceClosure> make_wale_closure(const TurbulenceConstants& C);

/// The closure of turbulence.model (not laminar).
std::unique_ptr<TurbulenceClosure> make_turbulence_closure(TurbulenceModel model, const CaseParameters& p,
                                                           const TurbulenceConstants& C);

}  // namespace demvof
