#pragma once
// Geometric VOF: PLIC reconstruction with Youngs normals and directionally split,
// exactly conservative advection after Weymouth & Yue (2010, J. Comput. Phys. 229,
// 2853-2865). With a discretely divergence-free velocity and CFL <= 1/2 per direction
// the liquid volume is conserved to round-off and 0 <= alpha <= 1 holds.
// See docs/theory.md, "VOF advection".
#include <array>
#include <functional>

#include "case/schema.hpp"
#include "solver/module.hpp"
#include "vof/initial_shape.hpp"

namespace demvof {

/// A flow solver that transports momentum with the VOF mass fluxes (consistent mass and
/// momentum transport) listens to every directional sweep through this hook.
class VofSweepHook {
 public:
  virtual ~VofSweepHook() = default;
  /// Sweep along d: liquid and total volume fluxes through the low face of every cell
  /// (and the high boundary face), in units of the cell volume (Courant numbers times
  /// face porosity), known before alpha changes.
  virtual void fluxes_ready(int d, const std::vector<double>& liquid_flux, const std::vector<double>& volume_flux) = 0;
  /// alpha has been updated by the sweep along d.
  virtual void alpha_updated(int d) = 0;
};

class VofAdvection : public Module {
 public:
  static void register_keys(Schema& schema);
  explicit VofAdvection(const CaseParameters& p);

  std::string name() const override { return "vof"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& state) override;
  TimeStepBound time_step_bound(const State& state) const override;
  void advance(State& state, double dt) override;
  void diagnostics(const State& state, Diagnostics& out) const override;
  CheckpointScalars checkpoint_scalars() const override;
  void restore_scalars(const CheckpointScalars& s) override;

  /// Transport over dt in a medium of porosity eps (volume-averaged form
  /// d(eps alpha)/dt + div(eps alpha u) = 0): eps_old during the sweeps, eps_new at the end
  /// (null: eps = 1). Liquid volume sum(eps alpha) is conserved to round-off; alpha stays
  /// in [0, 1] as far as the face velocities satisfy div(eps_f u) = -(eps_new - eps_old)/dt.
  void transport(State& state, double dt, const std::vector<double>* eps_old, const std::vector<double>* eps_new,
                 VofSweepHook* hook);
  /// Ghost values of alpha (default Grid::fill_ghosts); a flow solver with open sides
  /// sets air beyond them.
  void set_ghost_filler(std::function<void(const Grid&, std::vector<double>&)> f) { fill_ghosts_ = std::move(f); }
  /// Porosity used by the diagnostics (liquid volume = sum eps alpha dV); null: 1.
  void set_porosity(const std::vector<double>* eps) { eps_ = eps; }
  /// Per direction, marks (> 1/2) of the faces whose porosity is 1 whatever their cells'
  /// (a turning blade's: TwoPhaseFlow::face_porosity); nulls: none.
  void set_whole_faces(const std::array<const double*, 3>& marks) { whole_faces_ = marks; }
  /// The cells' porosity whose face means weight the fluxes, when it is not the sweeps'
  /// eps_old: the sub-steps of one projected step take the projection's (the
  /// velocity's divergence matches it), while the cells' eps moves on through them; null:
  /// eps_old.
  void set_face_porosity(const std::vector<double>* eps) { face_eps_ = eps; }
  /// W&Y's frozen indicator cc (1 where alpha > 1/2 at the start of the step).
  const std::vector<double>& dilation_indicator() const { return cc_; }
  /// Initial liquid volume, for drift diagnostics.
  double initial_volume() const { return initial_volume_; }
  void set_initial_volume(double v) { initial_volume_ = v; }
  /// Liquid volume that has left through open sides since the start (m^3).
  double outflow() const { return outflow_; }
  void set_outflow(double v) { outflow_ = v; }

  /// Weymouth & Yue's bound on the directional Courant number.
  static constexpr double kMaxCfl = 0.5;

 private:
  void sweep(State& state, int d, double dt, const std::vector<double>* eps, VofSweepHook* hook);
  void reconstruct(const Grid& g, const std::vector<double>& alpha);

  enum class Normal { mixed, youngs };
  InitialShape shape_;
  double cfl_;
  Normal normal_;
  bool track_shape_error_;
  double initial_volume_ = 0.0;
  double outflow_ = 0.0;  // liquid volume that left through the boundary (open sides)
  // work arrays (padded layout), kept to avoid allocation in the time loop
  std::vector<double> cc_, mx_, my_, mz_, plane_, flux_, vflux_, divsum_;
  std::function<void(const Grid&, std::vector<double>&)> fill_ghosts_;
  const std::vector<double>* eps_ = nullptr;
  std::array<const double*, 3> whole_faces_{nullptr, nullptr, nullptr};
  const std::vector<double>* face_eps_ = nullptr;
};

/// Youngs' normal (pointing out of the liquid) of cell (i,j,k): minus the 27-point
/// gradient of alpha with weights (1,2,1) x (1,2,1) across each direction.
Vec3 youngs_normal(const Grid& g, const std::vector<double>& alpha, int i, int j, int k);

/// Mixed Youngs-Centred normal (Aulisa et al. 2007), L1-normalised: the best of three
/// centred-column (height-function) normals, or Youngs' where that is steeper.
Vec3 mixed_youngs_centred_normal(const Grid& g, const std::vector<double>& alpha, int i, int j, int k);

}  // namespace demvof
