#pragma once
// A prescribed, exactly (discretely) divergence-free velocity field for transport tests
// and the VOF validation cases. Face velocities are the discrete curl of a vector potential
// A sampled on cell edges, so sum of face fluxes of every cell is zero to round-off and
// a conservative VOF scheme keeps the liquid volume to round-off. See docs/theory.md,
// "Prescribed flows".
#include <optional>

#include "case/schema.hpp"
#include "solver/module.hpp"

namespace demvof {

class PrescribedFlow : public Module {
 public:
  static void register_keys(Schema& schema);
  explicit PrescribedFlow(const CaseParameters& p);

  std::string name() const override { return "flow"; }
  std::string description() const override;
  void setup(State& state) override;
  void initialize(State& state) override;
  void prepare(State& state) override;
  void begin_step(State& state) override;
  void advance(State& state, double dt) override;
  void diagnostics(const State& state, Diagnostics& out) const override;

  /// Time modulation g(t): cos(pi t / period), or 1 for a steady field.
  double modulation(double t) const;

 private:
  void set_faces(State& state, double t);
  std::string kind_;
  std::optional<double> period_;
  double omega_ = 0.0;
  Vec3 centre_ = Vec3::Zero();
  double radius_ = 0.0;
  Vec3 uniform_ = Vec3::Zero();
  std::vector<double> base_[3];  // face velocities at g = 1
  double max_speed_ = 0.0;       // max |u| over faces at g = 1
  double current_g_ = 1.0;
};

}  // namespace demvof
