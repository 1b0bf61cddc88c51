#pragma once
// A physics module joins the time step through this lifecycle (after Lethe's auxiliary
// physics): setup, initial conditions, a time-step bound, advance, diagnostics and its
// own checkpoint scalars. The Simulation calls them in registration order; the order of
// one time step is therefore readable in Simulation::advance_one_step.
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/timer.hpp"
#include "solver/state.hpp"

namespace demvof {

struct TimeStepBound {
  double target = std::numeric_limits<double>::infinity();  ///< what the adaptive step uses
  double safe = std::numeric_limits<double>::infinity();    ///< hard stability bound
  std::string reason;                                       ///< e.g. "vof CFL 0.4"
};

using Diagnostics = std::vector<std::pair<std::string, double>>;

/// Named scalars a module stores in a checkpoint (beyond its registered fields).
using CheckpointScalars = std::vector<std::pair<std::string, double>>;
/// Named arrays a module stores in a checkpoint (particles, contact histories, ...).
using CheckpointArrays = std::vector<std::pair<std::string, std::vector<double>>>;

class Module {
 public:
  virtual ~Module() = default;
  virtual std::string name() const = 0;
  /// One line for the run header and summary.json: which model, which options.
  virtual std::string description() const = 0;
  /// Register fields and output quantities on the state.
  virtual void setup(State& state) = 0;
  /// Initial conditions (not called on restart).
  virtual void initialize(State& state) = 0;
  /// Called once before the first step, for new runs and restarts alike.
  virtual void prepare(State& /*state*/) {}
  /// Called at the start of every step, before the time step is chosen.
  virtual void begin_step(State& /*state*/) {}
  virtual TimeStepBound time_step_bound(const State& /*state*/) const { return {}; }
  /// A sub-cycled module (DEM inside the fluid step) bounds its own step here instead
  /// of limiting the global one: it is advanced ceil(dt / bound) times with equal
  /// sub-steps, state.time running through the step. Infinite: no sub-cycling.
  virtual double substep_bound(const State& /*state*/) const { return std::numeric_limits<double>::infinity(); }
  virtual void advance(State& state, double dt) = 0;
  virtual void diagnostics(const State& /*state*/, Diagnostics& /*out*/) const {}
  virtual CheckpointScalars checkpoint_scalars() const { return {}; }
  virtual void restore_scalars(const CheckpointScalars& /*scalars*/) {}
  /// A scheduled property change (solver/schedule.hpp): whether this module owns the key,
  /// and taking the new value. Every module that owns it takes it.
  virtual bool accepts_change(const std::string& /*key*/) const { return false; }
  virtual void apply_change(const std::string& /*key*/, double /*value*/) {}
  virtual CheckpointArrays checkpoint_arrays() const { return {}; }
  /// Called after restore_scalars with every array the module wrote.
  virtual void restore_arrays(const CheckpointArrays& /*arrays*/) {}
  /// Wall seconds of the parts of this module's step, where it times them (the summary
  /// and the end-of-run report list them under the module); null where it does not.
  virtual const ModuleTimers* part_timers() const { return nullptr; }
};

}  // namespace demvof
