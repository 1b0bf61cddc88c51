#pragma once
// The `demvof` sub-commands. Each returns the process exit code:
// 0 ok, 2 bad input, 3 numerical failure, 130 interrupted.
#include <string>
#include <vector>

namespace demvof {
class Simulation;
class CaseParameters;
}  // namespace demvof

namespace demvof::app {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitNumerical = 3;
constexpr int kExitInterrupted = 130;

struct RunOptions {
  std::string case_file;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::string restart_file;
  int threads = 0;
  bool images = false;                        ///< run the case's Catalyst pipelines (PNG images)
  std::string live_url;                       ///< Catalyst Live: HOST:PORT of a ParaView GUI; empty: off
  std::vector<std::string> catalyst_scripts;  ///< own Catalyst scripts to run as well
};

int run_case(const RunOptions& o);
int validate_case(const std::string& case_file, const std::vector<std::string>& overrides);
int print_info();
int print_schema(bool markdown);
int geometry_report(const std::string& case_file, const std::vector<std::string>& overrides, const std::string& out_dir);

struct BenchOptions {
  std::string name;
  int threads = 0;
  bool json = false;
  int cells = 64;
  int steps = 20;
  long particles = 50000;
  std::string phase = "both";  ///< dem: dilute, bed or both
  /// dem: file of the settled bed; read when it exists (settling skipped), else written after settling
  std::string bed_state;
  bool cells_set = false, steps_set = false;  ///< given on the command line
  double end_time = 0.25;      ///< fluid: simulated end of the dam break; catalyst: of the case
  bool end_set = false;
  std::string case_file;       ///< catalyst: the case (default cases/demo.toml)
};
int run_bench(const BenchOptions& o);
/// `demvof bench catalyst`: the wall time Catalyst adds to a case (the demo by default).
int run_catalyst_bench(const BenchOptions& o);

}  // namespace demvof::app
