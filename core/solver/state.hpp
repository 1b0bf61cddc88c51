#pragma once
// Everything a run advances. Modules register the fields they own; output, checkpoints
// and NaN detection walk the registry, so a new module's fields are written and
// restarted without touching the writers.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "dem/walls.hpp"
#include "grid/grid.hpp"

namespace demvof {

enum class FieldLocation { cell, face_x, face_y, face_z };

/// Registry names of the face-normal velocity components (the flow module owns them).
inline const char* face_velocity_name(int d) {
  static const char* names[3] = {"u_x", "u_y", "u_z"};
  return names[d];
}

/// Registry names a turning immersed impeller (geometry/rotating_impeller.cpp) publishes
/// each step for the turbulence's wall functions: 1 on the faces it forces, else 0 ...
inline const char* impeller_face_name(int d) {
  static const char* names[3] = {"impeller_face_x", "impeller_face_y", "impeller_face_z"};
  return names[d];
}
/// ... and its velocity omega x r at the cell centres of its forcing region (x, y).
inline const char* impeller_velocity_name(int c) {
  static const char* names[2] = {"impeller_velocity_x", "impeller_velocity_y"};
  return names[c];
}

struct FieldEntry {
  std::string name;
  FieldLocation location = FieldLocation::cell;
  std::vector<double> data;  ///< padded layout of Grid
  bool checkpointed = true;  ///< part of the state a restart needs
};

/// A cell-centred output quantity (1 or 3 components), computed when written.
struct OutputQuantity {
  std::string name;
  int components = 1;
  /// Fills `out` with components * nx*ny*nz values, C order (z, y, x, component).
  std::function<void(std::vector<double>& out)> compute;
};

/// Particle arrays for output (structure of arrays); filled by the DEM module.
struct ParticleView {
  std::size_t count = 0;
  std::vector<double> position;  ///< 3 * count
  std::map<std::string, std::vector<double>> scalars;  ///< name -> count values
  std::map<std::string, std::vector<double>> vectors;  ///< name -> 3 * count values
};

/// A triangle surface for visualisation (the vessel, the impeller at its current angle).
struct SurfaceView {
  std::vector<double> points;  ///< 3 per vertex, m
  std::vector<int> triangles;  ///< 3 vertex indices per triangle
};

/// A named surface a module publishes; `at(time)` returns it as it stands at that time.
struct SurfaceSource {
  std::string name;
  std::function<SurfaceView(double time)> at;
};

class FieldRegistry {
 public:
  std::vector<double>& add(const Grid& g, const std::string& name, FieldLocation loc, bool checkpointed = true);
  std::vector<double>& get(const std::string& name);
  const std::vector<double>& get(const std::string& name) const;
  bool has(const std::string& name) const;
  std::vector<FieldEntry>& entries() { return entries_; }
  const std::vector<FieldEntry>& entries() const { return entries_; }

 private:
  std::vector<FieldEntry> entries_;  // stable order: registration order
};

struct State {
  Grid grid;
  double time = 0.0;
  long step = 0;
  FieldRegistry fields;
  std::vector<OutputQuantity> outputs;
  /// Filled by a particle module; null when the case has no particles.
  std::function<ParticleView()> particles;
  /// Solid surfaces for in-situ visualisation (geometry modules add them); not state.
  std::vector<SurfaceSource> surfaces;
  /// Immersed moving bodies (the rotating impeller) impose their velocity on the
  /// predictor face velocities through these, after the fluid's forces and before its
  /// projection (direct forcing, Fadlun et al. 2000): f(state, dt).
  std::vector<std::function<void(State&, double)>> velocity_forcing;
  /// Walls for the particles from the geometry (vessel, baffles, impeller), added at set-up;
  /// when present they hold the particles instead of the domain's box faces.
  std::vector<dem::Wall> particle_walls;
  /// Set by the fluid-particle coupling; called by the flow module at the start of its
  /// step, after the DEM has moved the particles to t + dt: writes the porosity at t + dt
  /// into "porosity" (interior cells) and the particles' reaction force density into the
  /// face fields "particle_force_x|y|z" (N/m^3): f(state, dt).
  std::function<void(State&, double)> particle_feedback;
  /// Upper bound of |u| on faces over the coming step, published by the flow module
  /// before the time step is chosen (CFL limits of the transport modules use it).
  double speed_bound = 0.0;
};

}  // namespace demvof
