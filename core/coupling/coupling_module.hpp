#pragma once
// DEM-VOF coupling (paper eqs 9-10, 14-17): the particles' volume becomes the fluid's
// porosity eps, and the fluid's forces act on the particles, the drag returning to the
// fluid as the exchange term f_pf. One exchange per fluid step:
//
//   1. (this module's advance, first in the step) at t^n, each particle reads the fluid
//      where it is (mixture density and viscosity from alpha, velocity, pressure
//      gradient) and gets its drag coefficient beta, the fluid velocity and its explicit
//      fluid force (-V_p grad p); the DEM holds them through its sub-steps and applies
//      the drag implicitly;
//   2. the DEM advances to t^{n+1} in sub-steps (DemModule, sub-cycled);
//   3. the flow module calls feedback(): eps^{n+1} from the particles' new positions
//      through the porosity kernel, and the drag on the fluid, beta (v_p - u), spread by
//      the same kernel onto the faces and applied implicitly in u, before its projection. The projection then makes
//      div(eps u) = -d(eps)/dt, and the VOF carries eps alpha, so a particle entering the
//      liquid raises it by exactly its volume.
//
// Only the drag returns to the fluid: the pressure-gradient force on the particles is
// the (1 - eps) share of -grad p that the eps factor of the fluid equation already
// removes (eq 14).
#include <array>
#include <string>
#include <vector>

#include "case/schema.hpp"
#include "coupling/drag_law.hpp"
#include "coupling/porosity_kernel.hpp"
#include "coupling/self_induced_velocity.hpp"
#include "fluid/two_phase_flow.hpp"
#include "solver/module.hpp"

namespace demvof {

class DemModule;

class FluidParticleCoupling : public Module {
 public:
  static void register_keys(Schema& schema);
  FluidParticleCoupling(const CaseParameters& p, DemModule& dem);

  std::string name() const override { return "coupling"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& /*state*/) override {}
  void prepare(State& state) override;
  /// The particles cross at most particle_cfl cells per fluid step (with gravity's
  /// increment over the step), so the porosity and the exchange follow them.
  TimeStepBound time_step_bound(const State& state) const override;
  void advance(State& state, double dt) override;
  CheckpointScalars checkpoint_scalars() const override;
  void restore_scalars(const CheckpointScalars& scalars) override;
  CheckpointArrays checkpoint_arrays() const override;
  void restore_arrays(const CheckpointArrays& arrays) override;
  /// Registry name of the cell pressure the particles feel (-V_p grad p).
  static const char* particle_pressure_name();
  void diagnostics(const State& state, Diagnostics& out) const override;
  bool accepts_change(const std::string& key) const override;
  void apply_change(const std::string& key, double value) override;

 private:
  /// eps from the particles' current positions (and, two-way, the reaction) into the state.
  void feedback(State& state, double dt);
  void update_porosity(State& state);
  /// The cells that take the particles' volume: those with a face the walls leave open
  /// (kernel_.fluid_cells), found once the geometry has closed its faces.
  void find_receiving_cells(const State& state);
  /// Two-way with the correction: the reaction's share of each particle's disturbance, and
  /// the disturbance advanced over the step.
  void advance_self_induced(const State& state, double dt);
  /// The velocity gradient at the particles is needed: the convective part (u_f . grad) u_f
  /// of the virtual mass's Du_f/Dt, the vorticity of the torque and the Magnus lift.
  bool uses_velocity_gradient() const { return virtual_mass_ || torque_ || magnus_ || saffman_; }
  /// The cell-centred fluid velocity the gradient is taken from.
  void fill_cell_velocity(State& state);
  void hold_pressure(State& state, double dt);  // the pressure the particles feel this step
  static const char* previous_velocity_name(int d);
  /// Face values along d of a cell density: the mean of the two cells (walls: 0).
  static void cells_to_faces(const Grid& g, const std::vector<double>& cell, std::vector<double>& face, int d);

  DemModule& dem_;
  bool two_way_;
  bool pressure_gradient_;  // -V_p grad p
  bool pressure_relaxation_;  // the pressure force relaxed by the displaced added mass
  double relaxation_margin_;  // ... taken this many times over
  bool have_force_ = false;   // the particles' pressure_force holds the last step's
  std::vector<double> restored_force_;  // from a checkpoint, until prepare() puts it in place
  bool archimedes_;         // -rho_f(alpha) V_p g instead
  bool virtual_mass_;       // C_vm rho_f V_p (Du_f/Dt - dv_p/dt), dv_p/dt implicit
  double vm_coefficient_;
  bool torque_;             // rotational drag pi mu d^3 (curl u_f / 2 - w), implicit
  bool magnus_;             // Rubinow-Keller lift (pi/8) rho_f d^3 (u_f - v) x (w - curl u_f / 2)
  bool stress_force_;       // V_p div(tau - rho <u'u'>), from the fluid's stress acceleration
  bool saffman_;            // Saffman lift with Mei's correction, c_S (u_f - v) x curl(u_f)
  bool basset_;             // Basset history force (the DEM engine keeps the history)
  bool capillary_;          // V_p f_s, the fluid's CSF force density at the particle
  bool self_induced_;       // remove the particle's own disturbance from the velocity it reads
  std::string case_file_;   // for errors found at set-up
  double basset_window_;    // the kernel holds to 1e-3 up to this age, s
  double basset_t_min_ = 0.0, basset_error_ = 0.0;
  double previous_time_;    // of the fluid velocity kept for du_f/dt (NaN: none yet)
  std::array<std::vector<double>, 3> velocity_cells_;  // cell-centred u_f components (velocity gradient)
  const coupling::DragLaw* drag_;  // nullptr: no drag
  coupling::KernelOptions kernel_;
  std::vector<char> receiving_;  // padded layout: 1 where the kernel may put a share
  double min_porosity_;
  double particle_cfl_;
  Vec3 gravity_;
  FluidProperties props_;  // the phases' properties, mixed in alpha at a particle
  coupling::KernelWeights weights_;
  std::vector<double> solid_, reaction_, beta_cells_;
  double last_dt_ = 0.0;        // the last fluid step (the one the pressure was made for)
  bool have_pressure_ = false;  // the particles' pressure holds a step's
  std::array<std::vector<double>, 3> force_cells_;
  long clipped_cells_ = 0;
  coupling::SelfInducedKernel self_induced_kernel_;
  // RSD sample regions (paper eq 19): 3 axial layers x 3 equal-area annuli x 3 sectors of
  // the vessel's cylinder up to the liquid level, or, without a vessel, 3 x 3 x 3 equal
  // boxes of the domain up to the current level
  bool rsd_cylinder_ = false;
  Vec3 rsd_axis_ = Vec3::Zero();
  double rsd_radius_ = 0.0, rsd_z0_ = 0.0, rsd_height_ = 0.0;
  /// Relative standard deviation of the particle counts over the 27 regions.
  double rsd(const State& state) const;
  /// Share of the particles at rest in the bed on the vessel's bottom (see the definition).
  double bottom_fraction() const;
  void set_bottom_criterion(const CaseParameters& p);
  void set_bed_top();
  double head_height_ = 0.0;  // m, the elliptical head's depth (0: flat)
  double bed_top_ = 0.0;     // m: a particle with its centre below this is in the bottom bed ...
  double rest_speed_ = 0.0;  // m/s: ... and rests there when slower than this
  bool warned_clip_ = false;
};

}  // namespace demvof
