#pragma once
// Shared by the tests that run a stirred-tank case: the case with its geometry modules
// (the tank's walls and the turning impeller), as `demvof run` builds it.
#include <memory>
#include <string>
#include <vector>

#include "geometry/geometry_modules.hpp"
#include "support.hpp"

namespace demvof::test {

/// The case file `case_file` (absolute, or relative to the source tree) with `overrides`,
/// run into `dir` from its start or from `restart`; the simulation after the run, whose
/// result is in `result`.
inline std::unique_ptr<Simulation> run_tank_case(const std::string& case_file, std::vector<std::string> overrides,
                                                 const std::string& dir, RunResult& result,
                                                 const std::string& restart = "") {
  const std::string path = case_file.front() == '/' ? case_file : std::string(DEMVOF_SOURCE_DIR) + "/" + case_file;
  overrides.push_back("output.progress_interval=1000");
  const CaseParameters p = load_case_file(case_schema(), path, overrides);
  auto sim = make_simulation(p, dir);
  geometry::add_geometry_modules(*sim, p);
  sim->start(restart);
  result = sim->run();
  return sim;
}

}  // namespace demvof::test
