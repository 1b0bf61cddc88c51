#pragma once
// Observers (writers, the Catalyst adaptor, the GUI bridge) subscribe to step events;
// the solver never calls them by name.
#include <limits>

#include "solver/module.hpp"

namespace demvof {

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  virtual std::string name() const = 0;
  /// After initial conditions (or restart), before the first step.
  virtual void on_start(const Simulation& /*sim*/) {}
  /// After every completed step, with that step's diagnostics.
  virtual void on_step(const Simulation& /*sim*/, const Diagnostics& /*diag*/) {}
  /// At each output time (including t = 0 and the end).
  virtual void on_output(const Simulation& /*sim*/, const Diagnostics& /*diag*/) {}
  virtual void on_finish(const Simulation& /*sim*/) {}
  /// A simulated time the observer wants a step to end on (its own output times); the
  /// simulation cuts its step to reach it. Infinity: none.
  virtual double next_event_time(const Simulation& /*sim*/) const { return std::numeric_limits<double>::infinity(); }
};

}  // namespace demvof
