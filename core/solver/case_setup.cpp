#include "solver/case_setup.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "case/geometry_keys.hpp"
#include "dem/dem_module.hpp"
#include "flow/prescribed_flow.hpp"
#include "coupling/coupling_module.hpp"
#include "fluid/two_phase_flow.hpp"
#include "io/catalyst_keys.hpp"
#include "io/field_writer.hpp"
#include "io/timeseries_writer.hpp"
#include "turbulence/turbulence_module.hpp"
#include "vof/initial_shape.hpp"
#include "vof/vof_advection.hpp"

namespace demvof {

namespace {

void register_solver_keys(Schema& s) {
  s.add_section("case", "What the case is.");
  s.add({.key = "case.name", .type = ValueType::string, .description = "Name shown in the output and summary",
         .default_value = Value{std::string("unnamed")}});
  s.add({.key = "case.description", .type = ValueType::string, .description = "Free text",
         .default_value = Value{std::string("")}});

  s.add_section("domain", "The box and its uniform grid of cubic cells.");
  s.add({.key = "domain.size", .type = ValueType::vec3, .dim = Dimension::length,
         .description = "Edge lengths of the box (x, y, z)", .required = true, .min = 0.0, .min_exclusive = true});
  s.add({.key = "domain.cells", .type = ValueType::int3,
         .description = "Cells along x, y, z; size / cells must be the same on every axis (cubic cells)",
         .required = true, .min = 1, .max = 4096});
  s.add({.key = "domain.origin", .type = ValueType::vec3, .dim = Dimension::length,
         .description = "Lower corner of the box", .default_value = Value{Vec3(0, 0, 0)}});
  s.add_check([](const CaseParameters& p) {
    const Vec3 L = p.vec3("domain.size");
    const Index3 n = p.int3("domain.cells");
    const double h0 = L[0] / n[0];
    for (int d = 1; d < 3; ++d) {
      const double hd = L[d] / n[static_cast<std::size_t>(d)];
      if (std::abs(hd - h0) > 1e-9 * h0) {
        std::ostringstream m;
        m.precision(9);
        m << "cells are not cubic: size/cells is " << h0 << " m along x but " << hd << " m along "
          << "xyz"[d] << "; adjust domain.cells or domain.size";
        p.fail("domain.cells", m.str());
      }
    }
    const double cells = static_cast<double>(n[0]) * n[1] * n[2];
    if (cells > 5e8) p.fail("domain.cells", "more than 5e8 cells do not fit in this machine's memory");
  });

  s.add_section("boundary", "Boundary condition on each pair of box faces.");
  for (const char* axis : {"x", "y", "z"})
    s.add({.key = std::string("boundary.") + axis, .type = ValueType::choice,
           .description = std::string("Both faces normal to ") + axis + ": `wall` or `periodic`",
           .default_value = Value{std::string("wall")}, .choices = {"wall", "periodic"}});

  s.add_section("time", "Time control. The step adapts to the tightest bound of the active modules.");
  s.add({.key = "time.end", .type = ValueType::real, .dim = Dimension::time, .description = "Simulated end time",
         .required = true, .min = 0.0, .min_exclusive = true});
  s.add({.key = "time.dt_max", .type = ValueType::real, .dim = Dimension::time,
         .description = "Upper limit of the adaptive time step", .min = 0.0, .min_exclusive = true});
  s.add({.key = "time.dt_fixed", .type = ValueType::real, .dim = Dimension::time,
         .description = "Fixed time step instead of the adaptive one; refused (exit 3) when above a module's "
                        "stability bound",
         .min = 0.0, .min_exclusive = true});
  s.add({.key = "time.max_steps", .type = ValueType::integer,
         .description = "Stop (with a checkpoint) after this many steps of this run", .min = 1});

  s.add_section("output", "What the run writes into its output folder.");
  s.add({.key = "output.interval", .type = ValueType::real, .dim = Dimension::time,
         .description = "Simulated time between field outputs; unset: initial and final state only",
         .min = 0.0, .min_exclusive = true});
  s.add({.key = "output.fields", .type = ValueType::string_list,
         .description = "Cell-centred fields to write (default: all that the active modules provide)",
         .default_value = Value{std::vector<std::string>{}},
         .choices = {"alpha", "velocity", "pressure", "porosity", "open_fraction", "turbulent_viscosity", "turbulent_kinetic_energy",
                     "turbulent_dissipation", "reynolds_stress_xx", "reynolds_stress_yy", "reynolds_stress_zz", "reynolds_stress_xy",
                     "reynolds_stress_xz", "reynolds_stress_yz"}});
  s.add({.key = "output.checkpoint_interval", .type = ValueType::real, .dim = Dimension::time,
         .description = "Simulated time between checkpoints (default: the output interval)", .min = 0.0,
         .min_exclusive = true});
  s.add({.key = "output.timeseries_every", .type = ValueType::integer,
         .description = "Steps between rows of timeseries.csv (rows are also written at every output time)",
         .default_value = Value{1L}, .min = 1});
  s.add({.key = "output.progress_interval", .type = ValueType::real, .dim = Dimension::time,
         .description = "Wall-clock seconds between progress lines", .default_value = Value{2.0}, .min = 0.0});
  s.add_check([](const CaseParameters& p) {
    if (p.has("output.interval") && p.real("output.interval") > p.real("time.end"))
      p.fail("output.interval", "is longer than time.end, so no intermediate output would be written");
  });
}

Schema build_schema() {
  Schema s;
  register_solver_keys(s);
  PrescribedFlow::register_keys(s);
  InitialShape::register_keys(s);
  VofAdvection::register_keys(s);
  DemModule::register_keys(s);
  TwoPhaseFlow::register_keys(s);
  FluidParticleCoupling::register_keys(s);
  TurbulenceModule::register_keys(s);
  register_schedule_keys(s);
  register_geometry_keys(s);
  register_catalyst_keys(s);
  return s;
}

}  // namespace

const Schema& case_schema() {
  static const Schema schema = build_schema();
  return schema;
}

Grid make_grid(const CaseParameters& p) {
  const Vec3 L = p.vec3("domain.size");
  const Index3 n = p.int3("domain.cells");
  std::array<BoundaryKind, 3> bc{};
  const char* keys[3] = {"boundary.x", "boundary.y", "boundary.z"};
  for (int d = 0; d < 3; ++d) bc[static_cast<std::size_t>(d)] = parse_boundary_kind(p.string(keys[d]));
  return Grid(n, L[0] / n[0], p.vec3("domain.origin"), bc, 2);
}

RunControl make_run_control(const CaseParameters& p) {
  RunControl c;
  c.end_time = p.real("time.end");
  if (p.has("time.dt_max")) c.dt_max = p.real("time.dt_max");
  if (p.has("time.dt_fixed")) c.dt_fixed = p.real("time.dt_fixed");
  if (p.has("time.max_steps")) c.max_steps = p.integer("time.max_steps");
  c.output_interval = p.real_or("output.interval", 0.0);
  c.checkpoint_interval = p.real_or("output.checkpoint_interval", 0.0);
  c.timeseries_every = p.integer("output.timeseries_every");
  c.progress_interval_s = p.real("output.progress_interval");
  c.schedule = parse_schedule(p);
  return c;
}

std::unique_ptr<Simulation> make_simulation(const CaseParameters& p, const std::string& out_dir) {
  auto sim = std::make_unique<Simulation>(p, make_grid(p), make_run_control(p), out_dir);
  // Registration order is the order of a time step: flow first (it sets the face
  // velocities for the step), then what the flow transports.
  const bool flow = p.string("flow.model") == "prescribed";
  if (p.string("coupling.model") != "none") {
    // coupled: the particles read the fluid at t^n and move to t^n+1 (the DEM sub-cycled),
    // then the fluid steps with their porosity and reaction (docs/theory.md, Coupling)
    auto dem = std::make_unique<DemModule>(p);
    sim->add_module(std::make_unique<FluidParticleCoupling>(p, *dem));
    sim->add_module(std::move(dem));
    sim->add_module(std::make_unique<TwoPhaseFlow>(p));
    if (p.string("turbulence.model") != "laminar") sim->add_module(std::make_unique<TurbulenceModule>(p));
  } else {
    if (p.string("flow.model") == "two_phase") sim->add_module(std::make_unique<TwoPhaseFlow>(p));  // owns the VOF
    // after the fluid: the closure advances with the step's end velocity, and the fluid's
    // next step reads its eddy viscosity
    if (p.string("flow.model") == "two_phase" && p.string("turbulence.model") != "laminar")
      sim->add_module(std::make_unique<TurbulenceModule>(p));
    if (flow) sim->add_module(std::make_unique<PrescribedFlow>(p));
    if (flow && p.boolean("vof.enabled") && p.string("interface.shape") != "none")
      sim->add_module(std::make_unique<VofAdvection>(p));
    if (p.string("particles.model") == "dem") sim->add_module(std::make_unique<DemModule>(p));
  }
  sim->add_observer(std::make_unique<io::FieldWriter>(out_dir, p.string_list("output.fields")));
  sim->add_observer(std::make_unique<io::TimeSeriesWriter>(out_dir + "/timeseries.csv", p.integer("output.timeseries_every")));
  return sim;
}

std::string describe_run(const Simulation& sim) {
  std::ostringstream s;
  const Grid& g = sim.state().grid;
  s << "case    " << sim.parameters().string("case.name") << " (" << sim.parameters().file() << ")\n";
  s << "grid    " << g.nx() << " x " << g.ny() << " x " << g.nz() << " cells of " << g.h() << " m, boundaries x "
    << to_string(g.boundary(0)) << ", y " << to_string(g.boundary(1)) << ", z " << to_string(g.boundary(2)) << "\n";
  s << "models  ";
  bool first = true;
  for (const auto& m : sim.modules()) {
    s << (first ? "" : "\n        ") << m->name() << ": " << m->description();
    first = false;
  }
  s << "\ntime    to " << sim.control().end_time << " s, "
    << (sim.control().dt_fixed ? "fixed dt " + std::to_string(*sim.control().dt_fixed) + " s" : "adaptive dt")
    << "\n";
  return s.str();
}

}  // namespace demvof
