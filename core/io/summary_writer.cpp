#include "io/summary_writer.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/build_info.hpp"
#include "common/error.hpp"
#include "solver/simulation.hpp"

namespace demvof::io {

void write_summary(const std::string& path, const Simulation& sim, const RunResult& result) {
  using nlohmann::json;
  const State& st = sim.state();
  json j;
  j["case"] = {{"file", sim.parameters().file()}, {"name", sim.parameters().string("case.name")},
               {"overrides", sim.parameters().overrides}};
  j["status"] = result.status == RunStatus::completed     ? "completed"
                : result.status == RunStatus::interrupted ? "interrupted"
                                                          : "numerical_failure";
  if (!result.message.empty()) j["message"] = result.message;
  if (!result.checkpoint.empty()) j["checkpoint"] = result.checkpoint;
  json models = json::array();
  for (const auto& m : sim.modules()) models.push_back({{"name", m->name()}, {"model", m->description()}});
  j["active_models"] = models;
  const Grid& g = st.grid;
  j["grid"] = {{"cells", {g.nx(), g.ny(), g.nz()}}, {"cell_size", g.h()}, {"cell_count", g.cell_count()}};
  json diag = json::object();
  for (const auto& [k, v] : sim.last_diagnostics()) diag[k] = std::isfinite(v) ? json(v) : json(nullptr);
  j["diagnostics"] = diag;
  const double wall = sim.wall_seconds();
  json wt = json::object();
  for (const auto& [name, e] : sim.timers().entries()) wt[name] = {{"seconds", e.seconds}, {"calls", e.calls}};
  for (const auto& m : sim.modules())  // the parts of a module's step, where it times them
    if (const ModuleTimers* parts = m->part_timers(); parts && wt.contains(m->name()))
      for (const auto& [part, e] : parts->entries()) wt[m->name()]["parts"][part] = {{"seconds", e.seconds}, {"calls", e.calls}};
  j["wall_time"] = {{"total_s", wall}, {"modules", wt}};
  if (!sim.max_substeps().empty()) j["max_substeps"] = sim.max_substeps();
  const long steps = sim.steps_this_run();
  const double simulated = st.time - sim.start_time();
  j["run"] = {{"steps", steps},
              {"final_step", st.step},
              {"final_time", st.time},
              {"threads", max_threads()},
              {"cell_steps_per_s", wall > 0 ? static_cast<double>(g.cell_count()) * static_cast<double>(steps) / wall : 0.0},
              {"steps_per_s", wall > 0 ? static_cast<double>(steps) / wall : 0.0},
              {"sim_s_per_wall_h", wall > 0 ? simulated / wall * 3600.0 : 0.0}};
  if (st.particles) {
    const double np = static_cast<double>(st.particles().count);
    j["run"]["particles"] = np;
    j["run"]["particle_steps_per_s"] = wall > 0 ? np * static_cast<double>(steps) / wall : 0.0;
  }
  json b = json::object();
  for (const auto& [k, v] : build_info()) b[k] = v;
  j["build"] = b;
  std::ofstream o(path);
  o << j.dump(2) << '\n';
  if (!o) throw IoError("cannot write " + path);
}

}  // namespace demvof::io
