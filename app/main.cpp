// demvof: command line entry point (CLI11).
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common/build_info.hpp"

int main(int argc, char** argv) {
  using namespace demvof::app;
  CLI::App cli{"demvof: DEM-VOF solver for turbulent free-surface flows with particles"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", demvof::version_string());

  RunOptions run;
  auto* run_cmd = cli.add_subcommand("run", "Run a case");
  run_cmd->add_option("case", run.case_file, "Case file (TOML)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("--out", run.out_dir, "Output folder (default: results/<case name>)");
  run_cmd->add_option("--set", run.overrides, "Override a case key: section.key=value (repeatable)");
  run_cmd->add_option("--restart", run.restart_file, "Continue from a checkpoint file");
  run_cmd->add_option("--threads", run.threads, "OpenMP threads (default: all cores)")->check(CLI::PositiveNumber);
  run_cmd->add_flag("--images", run.images, "Write the [catalyst] pipelines' images (PNG) under OUT/images; starts Xvfb when no DISPLAY is set");
  auto* live_opt = run_cmd->add_option("--live", run.live_url, "Send the data to a ParaView GUI with Catalyst > Connect open (HOST:PORT, default 127.0.0.1:22222)")
                       ->expected(0, 1);
  run_cmd->add_option("--catalyst", run.catalyst_scripts, "Also run this Catalyst script (version-2, e.g. saved by ParaView; repeatable)");

  std::string validate_file;
  std::vector<std::string> validate_overrides;
  auto* val_cmd = cli.add_subcommand("validate", "Check a case file and print the values it resolves to");
  val_cmd->add_option("case", validate_file, "Case file (TOML)")->required();
  val_cmd->add_option("--set", validate_overrides, "Override a case key: section.key=value (repeatable)");

  auto* info_cmd = cli.add_subcommand("info", "Versions, threads, build flags");

  bool markdown = false;
  auto* schema_cmd = cli.add_subcommand("schema", "Print every case key (the user guide's key reference)");
  schema_cmd->add_flag("--markdown", markdown, "As Markdown tables");

  std::string geo_case, geo_out;
  std::vector<std::string> geo_set;
  auto* geo_cmd = cli.add_subcommand("geometry", "Build, write and voxelise the tank parts of a case; JSON report on stdout");
  geo_cmd->add_option("case", geo_case, "Case file (TOML)")->required();
  geo_cmd->add_option("--out", geo_out, "Output folder (default results/NAME/geometry)");
  geo_cmd->add_option("--set", geo_set, "Override a key: section.key=value");

  BenchOptions bench;
  auto* bench_cmd = cli.add_subcommand("bench", "Run a named benchmark and print its throughput");
  bench_cmd->add_option("name", bench.name, "Benchmark: vof, dem, fluid, pressure, stirred-tank, turbulence, coupling, catalyst")->required();
  bench_cmd->add_option("--particles", bench.particles, "Spheres of the dem benchmark")->check(CLI::PositiveNumber);
  bench_cmd->add_option("--phase", bench.phase, "dem: dilute, bed or both")->check(CLI::IsMember({"dilute", "bed", "both"}));
  bench_cmd->add_option("--bed-state", bench.bed_state,
                        "dem: settled bed to reuse (read when the file exists, written after settling otherwise)");
  bench_cmd->add_option("--threads", bench.threads, "OpenMP threads")->check(CLI::PositiveNumber);
  bench_cmd->add_flag("--json", bench.json, "One JSON object on stdout");
  auto* cells_opt = bench_cmd->add_option("--cells", bench.cells, "Cells per axis (vof; fluid: the larger box, default 128; turbulence: the tank across, default 50)")->check(CLI::Range(8, 1024));
  auto* steps_opt = bench_cmd->add_option("--steps", bench.steps, "Steps to time (vof default 20; use 2000 for dem; fluid boxes 10)")->check(CLI::PositiveNumber);
  auto* end_opt = bench_cmd->add_option("--end", bench.end_time, "fluid: simulated end time of the dam break (s); catalyst: of the case (default 1)")->check(CLI::PositiveNumber);
  bench_cmd->add_option("--case", bench.case_file, "catalyst: the case to time (default cases/demo.toml)")->check(CLI::ExistingFile);

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  }
  if (*run_cmd) {
    if (live_opt->count() > 0 && run.live_url.empty()) run.live_url = "127.0.0.1:22222";
    return run_case(run);
  }
  if (*val_cmd) return validate_case(validate_file, validate_overrides);
  if (*info_cmd) return print_info();
  if (*schema_cmd) return print_schema(markdown);
  if (*geo_cmd) return geometry_report(geo_case, geo_set, geo_out);
  if (*bench_cmd) {
    bench.cells_set = cells_opt->count() > 0;
    bench.steps_set = steps_opt->count() > 0;
    bench.end_set = end_opt->count() > 0;
    return run_bench(bench);
  }
  return kExitBadInput;
}
