#pragma once
// Incompressible two-phase (liquid-gas) flow on the MAC grid, volume-averaged with a
// porosity eps (paper eqs 5-13): one velocity and pressure, density and viscosity mixed
// linearly in alpha, geometric VOF for alpha, momentum transported with the VOF mass
// fluxes, explicit viscous stresses, gravity, balanced-force CSF surface tension with
// height-function curvature, and a fractional-step projection solved by MGPCG.
//
// One step from t to t + dt (the order is the algorithm):
//   1. viscous acceleration from u^n;
//   2. porosity eps^{n+1} (prescribed; later from the particles);
//   3. u* = u^n + dt (viscous + g + sigma kappa grad(alpha) / rho) on the faces;
//   4. projection: div(eps_f / rho_f grad p) = (div(eps_f u*) + (eps^{n+1} - eps^n)/dt)/dt,
//      u = u* - dt / rho_f grad p, with eps_f and rho from the start of the step;
//   5. VOF sweeps of eps*alpha with that velocity, the momentum riding on the same mass
//      fluxes: alpha^{n+1}, u^{n+1}.
// See docs/theory.md, "Two-phase flow".
#include <algorithm>
#include <array>
#include <memory>

#include "case/schema.hpp"
#include "common/timer.hpp"
#include "fluid/fluid_boundary.hpp"
#include "fluid/momentum_transport.hpp"
#include "fluid/prescribed_porosity.hpp"
#include "fluid/pressure_solver.hpp"
#include "fluid/sealed_cells.hpp"
#include "solver/module.hpp"
#include "vof/curvature.hpp"
#include "vof/vof_advection.hpp"

namespace demvof {

struct FluidProperties {
  double rho_liquid = 1000.0, rho_gas = 1.2;
  double mu_liquid = 1e-3, mu_gas = 1.8e-5;
  double sigma = 0.0;
  double rho(double alpha) const { return rho_gas + (rho_liquid - rho_gas) * alpha; }
  double mu(double alpha) const { return mu_gas + (mu_liquid - mu_gas) * alpha; }
  /// Take a scheduled change of fluid.liquid_density, gas_density, liquid_viscosity or
  /// gas_viscosity (solver/schedule.hpp); false for any other key.
  bool apply(const std::string& key, double value) {
    double* slot = key == "fluid.liquid_density" ? &rho_liquid
                   : key == "fluid.gas_density"  ? &rho_gas
                   : key == "fluid.liquid_viscosity" ? &mu_liquid
                   : key == "fluid.gas_viscosity"    ? &mu_gas
                                                     : nullptr;
    if (slot) *slot = value;
    return slot != nullptr;
  }
  /// Whether apply() takes the key.
  static bool owns(const std::string& key) { return FluidProperties().apply(key, 0.0); }
  /// Largest kinematic viscosity anywhere (the mixture nu lies between the phases').
  double nu_max() const { return std::max(mu_liquid / rho_liquid, mu_gas / rho_gas); }
};

class TwoPhaseFlow : public Module {
 public:
  static void register_keys(Schema& schema);
  explicit TwoPhaseFlow(const CaseParameters& p);
  ~TwoPhaseFlow() override;

  std::string name() const override { return "fluid"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& state) override;
  void prepare(State& state) override;
  void begin_step(State& state) override;
  TimeStepBound time_step_bound(const State& state) const override;
  void advance(State& state, double dt) override;
  void diagnostics(const State& state, Diagnostics& out) const override;
  bool accepts_change(const std::string& key) const override;
  void apply_change(const std::string& key, double value) override;
  CheckpointScalars checkpoint_scalars() const override;
  void restore_scalars(const CheckpointScalars& s) override;

  /// Registry name of the face open fraction along d ("open_fraction_x", ...), the
  /// geometry's hook: a face is closed (zero velocity, no pressure coupling) where it
  /// is below 1/2, open with its full area otherwise. Fractional faces (cut cells) are
  /// not yet used as such.
  static const char* open_fraction_name(int d);
  /// Registry name of a moving solid's velocity on faces along d ("solid_velocity_x",
  /// ...), m/s: registered by a geometry whose solids move (a turning vessel); closed
  /// faces carry it instead of zero. It must be discretely divergence-free in every
  /// solid cell (the VOF carries what flows through), and its flux through the closed
  /// faces of the fluid region must sum to zero.
  static const char* solid_velocity_name(int d);
  /// Registry name of component (i, j) of the turbulence model's explicit stress per unit
  /// mass ("turbulent_stress_xy", ...; symmetric), m^2/s^2, cell-centred: its divergence
  /// joins the viscous acceleration as it is (kinematic, so that the stress of the
  /// liquid's cells does not accelerate the air of the face beside them). The eddy
  /// viscosity comes as the cell field "turbulent_viscosity" (Pa s), added to the
  /// molecular one.
  static const char* turbulent_stress_name(int i, int j);
  /// 1 on the cell edges (along axis a, at each cell's low corner in the other two) that
  /// lie inside the fluid, 0 on walls, where the turbulent stress vanishes and the eddy
  /// viscosity is the wall functions'; published by every turbulence model.
  static const char* turbulent_stress_edge_name(int a);
  /// Registry name of the stress acceleration on faces along d ("stress_acceleration_x",
  /// ...), m/s^2: div(tau) / rho_f + div(T) (T per unit mass) of the last step, published when
  /// the particles feel the stress force (coupling.stress_force).
  static const char* stress_acceleration_name(int d);
  /// Face fields of the CSF force per volume, sigma kappa grad(alpha), of the last step
  /// (published for the particles' capillary force).
  static const char* capillary_force_name(int d);
  /// Registry name of the particles' pull on the fluid on faces along d
  /// ("particle_force_x", ...), N/m^3: the kernel sum of beta v_p per volume, registered
  /// by the coupling when it is on.
  static const char* particle_force_name(int d);
  /// Registry name of the particles' drag coefficient density on faces along d
  /// ("particle_drag_x", ...), kg/(m^3 s): with particle_force (= sum of beta v_p per
  /// volume) the drag beta (v_p - u) is applied implicitly in u.
  static const char* particle_drag_name(int d);

  /// Wall seconds spent in each part of the step (`demvof bench fluid`, the summary).
  const ModuleTimers* part_timers() const override { return &parts_; }
  int last_pressure_iterations() const { return last_iterations_; }

  /// Time-step limits (s) for the current state: advective CFL, gravity, capillary
  /// (Brackbill, Kothe & Zemach 1992) and explicit viscous.
  struct Limits {
    double advective, gravity, capillary, viscous;
  };
  Limits limits(const State& state) const;

 private:
  void viscous_acceleration(const State& state);
  void impose_wall_velocity(State& state);
  /// Largest diagonal of the explicit viscous operator over the faces, 1/s (its inverse
  /// is the forward-Euler step limit); fills the cell viscosities and densities on the way.
  double viscous_rate(const State& state);
  /// The viscosity of a shear stress on a cell edge (Pa s). The molecular part is the
  /// mean mu of the edge's four cells. The eddy viscosity's part, mu_t = rho nu_t, is
  /// taken as the mean nu_t of the four cells times their harmonic mean density: in one
  /// phase it is the mean mu_t, and across the free surface it is the air's, so that the
  /// liquid's eddies neither drive the air face beside them with 1000 times its own
  /// viscosity (which set a stirred tank's explicit step to 1e-4 s) nor take the liquid's
  /// shear through the surface (layers in series: the harmonic mean). On the edges that
  /// lie on walls (`turbulent_stress_edge`, 0) it is the mean mu_t, which the wall
  /// functions set through the solid and ghost cells.
  struct EddyViscosity {
    const double* mu = nullptr;      // molecular, Pa s, per cell
    const double* mu_t = nullptr;    // eddy viscosity, Pa s, per cell (null: none)
    const double* nu_t = nullptr;    // mu_t / rho, m^2/s, per cell
    const double* inv_rho = nullptr; // 1 / rho, per cell
    const double* in_fluid[3] = {nullptr, nullptr, nullptr};  // edge masks along each axis (null: all fluid)
    /// Edge e (the edge of cells e, e - sc, e - sd, e - sc - sd, along axis 3 - c - d).
    double edge(long e, long sc, long sd, int axis) const {
      double m = 0.25 * (mu[e] + mu[e - sc] + mu[e - sd] + mu[e - sc - sd]);
      if (mu_t) {
        const double* in = in_fluid[axis];
        if (in && in[e] == 0.0)
          m += 0.25 * (mu_t[e] + mu_t[e - sc] + mu_t[e - sd] + mu_t[e - sc - sd]);
        else
          m += (nu_t[e] + nu_t[e - sc] + nu_t[e - sd] + nu_t[e - sc - sd]) /
               (inv_rho[e] + inv_rho[e - sc] + inv_rho[e - sd] + inv_rho[e - sc - sd]);
      }
      return std::max(0.0, m);
    }
  };
  EddyViscosity eddy_viscosity(const State& state) const;
  double viscous_rate_ = 0.0;
  void add_forces(State& state, double dt);
  void project(State& state, double dt);
  void transport(State& state, double dt);
  double max_divergence(const State& state, double dt) const;
  /// Largest face speed, scaled in porous cells to the Courant number the VOF sees
  /// (eps_new: the end-of-step porosity, when known).
  double max_face_speed(const State& state, const std::vector<double>* eps_new = nullptr) const;
  void record_initial_volume(const State& state);
  /// The pressure that holds the initial state at rest under gravity (one projection of
  /// u* = g over a unit step, the velocity left as it was).
  void initial_pressure(State& state);
  bool restored_ = false;
  bool porous_ = false;  // eps varies: prescribed, or supplied by the particles

  FluidProperties props_;
  FluidBoundaries bc_;
  PrescribedPorosity porosity_;
  Vec3 gravity_;
  bool gravity_on_, viscous_on_, advect_momentum_, surface_tension_on_;
  double cfl_;
  bool publish_stress_;
  bool publish_capillary_;
  std::vector<std::string> report_;
  PressureSolver::Options pressure_options_;
  VofAdvection vof_;
  ConsistentMomentumTransport momentum_;
  std::unique_ptr<PressureSolver> pressure_;
  std::unique_ptr<CurvatureEstimator> curvature_;
  ModuleTimers parts_;
  int last_iterations_ = 0;
  double last_residual_ = 0.0;
  double last_dt_ = 0.0;
  double last_divergence_ = 0.0;
  long blade_held_cells_ = 0;  // cells sealed by a blade that kept their porosity this step
  std::array<const double*, 3> whole_faces_{nullptr, nullptr, nullptr};  // the blade's marks: eps_f = 1
  int transport_substeps_ = 1;  // VOF sub-steps of the last step
  CurvatureStats last_curvature_{};
  // work arrays (padded layout)
  std::array<std::vector<double>, 3> accel_, beta_;
  // 1 / (1 + dt B / (eps rho)) on each face: the implicit particle drag's damping of the
  // step's velocity change, applied to the pressure correction too (see add_forces)
  std::array<std::vector<double>, 3> drag_damping_;
  bool drag_damped_ = false;  // the particles return a drag: the damping is in use this step
  std::vector<double> eps_old_, rhs_, kappa_, mu_cell_, rho_cell_, inv_rho_cell_, nut_cell_;
  std::array<std::vector<double>, 2> eps_sub_;
};

}  // namespace demvof
