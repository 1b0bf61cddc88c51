#pragma once
// The tank's solid parts in a two-phase run, first version: a staircase at cell
// resolution. A cell is fluid when less than half of it is solid; a face is open when
// both its cells are fluid and at least half of it is open (so a 2 mm blade or baffle
// on 4 mm cells still closes the faces it crosses). Fluid pockets that no open face
// connects to an open side (or to the main fluid body of a closed box) are closed too,
// since each would add a null space to the pressure problem. The fluid sees the closed
// faces through TwoPhaseFlow::open_fraction_name, and no liquid starts in a solid cell.
// The volume this staircase loses against the true open volume is reported
// (`staircase_volume_error`); fractional cut cells in the flow are the next step. The
// parts are voxelised once, at set-up (and again on restart: nothing is checkpointed).
#include <array>
#include <vector>

#include "geometry/tank_builder.hpp"
#include "solver/module.hpp"

namespace demvof::geometry {

class TankGeometry : public Module {
 public:
  explicit TankGeometry(const CaseParameters& p);
  std::string name() const override { return "geometry"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& state) override;
  /// The liquid surface height (m) at the axis and by the wall (see surface_heights()).
  struct SurfaceHeights {
    bool valid = false;
    double centre = 0.0, wall = 0.0;
  };
  SurfaceHeights surface_heights(const State& state) const;
  void advance(State& /*state*/, double /*dt*/) override {}
  void diagnostics(const State& state, Diagnostics& out) const override;

 private:
  CaseParameters params_;
  TankParts parts_;
  VoxelFractions voxels_;
  std::vector<unsigned char> fluid_;             // per cell: 1 = fluid (after the pocket fill)
  std::array<std::vector<double>, 3> open_;      // per face: 1 open, 0 closed
  double staircase_error_ = 0.0;
  double voxelise_seconds_ = 0.0;
  /// the parts as particle walls (a coupled or particle case): their count, memory and build time
  std::size_t particle_walls_ = 0, particle_wall_bytes_ = 0;
  double particle_wall_seconds_ = 0.0, particle_wall_spacing_ = 0.0;
  void add_particle_walls(State& state);
  double vessel_omega_ = 0.0;  // rad/s, positive anticlockwise seen from above
  void classify(const Grid& g);
  void apply_open_fractions(State& state) const;
  void register_turning_vessel(State& state) const;
};

}  // namespace demvof::geometry
