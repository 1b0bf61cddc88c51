// `demvof bench catalyst`: what in-situ images cost. The case (the demo by default) runs
// to --end three times in one process: without Catalyst, with its [catalyst] pipelines
// writing images every catalyst.interval, and without again; the overhead is the
// Catalyst run's extra wall time over the mean of the two plain runs. The one-time start
// (Python, ParaView's modules, the first render) is reported apart from the steady cost
// per execution, which is what a long run pays.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "case/case_loader.hpp"
#include "commands.hpp"
#include "common/build_info.hpp"
#include "common/timer.hpp"
#include "solver/case_setup.hpp"
#include "solver/simulation.hpp"
#ifdef DEMVOF_HAVE_CATALYST
#include "catalyst/catalyst_adaptor.hpp"
#include "catalyst/virtual_display.hpp"
#endif

namespace demvof::app {

int run_catalyst_bench(const BenchOptions& o) {
#ifndef DEMVOF_HAVE_CATALYST
  (void)o;
  std::fprintf(stderr, "demvof: error: bench catalyst needs a build with DEMVOF_WITH_CATALYST=ON\n");
  return kExitBadInput;
#else
  if (o.threads > 0) set_threads(o.threads);
  const std::string case_file = o.case_file.empty() ? std::string(DEMVOF_SOURCE_DIR) + "/cases/demo.toml" : o.case_file;
  const double end = o.end_set ? o.end_time : 1.0;
  const std::string scratch = (std::filesystem::temp_directory_path() / "demvof-bench-catalyst").string();
  std::filesystem::remove_all(scratch);
  std::vector<std::string> overrides{"output.progress_interval=1e9", "time.end=" + std::to_string(end)};
  const CaseParameters p = load_case_file(case_schema(), case_file, overrides);
  std::unique_ptr<catalyst::VirtualDisplay> display;

  struct Timing {
    double wall = 0.0, start = 0.0, catalyst = 0.0;
    long steps = 0, executions = 0;
  };
  auto timed_run = [&](bool with_catalyst, const std::string& out) {
    Timing r;
    const auto t0 = Clock::now();
    auto sim = make_simulation(p, out);
    add_geometry_modules(*sim, p);
    catalyst::CatalystAdaptor* adaptor = nullptr;
    if (with_catalyst) {
      auto settings = catalyst::make_settings(p, true, "", {}, out);
      std::filesystem::create_directories(out);
      if (!display) display = catalyst::VirtualDisplay::start_if_needed(out + "/xvfb.log");
      auto a = std::make_unique<catalyst::CatalystAdaptor>(std::move(settings));
      adaptor = a.get();
      sim->add_observer(std::move(a));
    }
    sim->start();
    r.start = seconds_since(t0);
    sim->run();
    r.wall = seconds_since(t0);
    r.steps = sim->steps_this_run();
    for (const auto& [name, e] : sim->timers().entries())
      if (name == "catalyst") r.catalyst = e.seconds;
    if (adaptor) r.executions = adaptor->executions();
    return r;
  };
  std::fprintf(stderr, "bench catalyst: %s to t = %g s, %d threads, images every %g s (in %s)\n", case_file.c_str(), end,
               max_threads(), p.real("catalyst.interval"), scratch.c_str());
  const Timing a = timed_run(false, scratch + "/plain-1");
  const Timing c = timed_run(true, scratch + "/catalyst");
  const Timing b = timed_run(false, scratch + "/plain-2");
  const double plain = 0.5 * (a.wall + b.wall), plain_start = 0.5 * (a.start + b.start);
  // steady: executions after the first (which sim->start() runs, with the one-time costs)
  const double per_execution = c.executions > 1 ? c.catalyst / static_cast<double>(c.executions - 1) : 0.0;
  const double steady_run = plain - plain_start;
  const double sim_time = end - 0.0;
  nlohmann::json j;
  j["name"] = "catalyst";
  j["case"] = case_file;
  j["simulated_s"] = sim_time;
  j["threads"] = max_threads();
  j["interval_s"] = p.real("catalyst.interval");
  j["pipelines"] = p.string_list("catalyst.pipelines");
  j["executions"] = c.executions;
  j["wall_plain_s"] = {a.wall, b.wall};
  j["wall_catalyst_s"] = c.wall;
  j["overhead_total"] = (c.wall - plain) / plain;
  j["catalyst_start_s"] = c.start - plain_start;
  j["seconds_per_execution"] = per_execution;
  j["plain_seconds_per_interval"] = steady_run / sim_time * p.real("catalyst.interval");
  j["overhead_steady"] = per_execution / (steady_run / sim_time * p.real("catalyst.interval"));
  j["sim_s_per_wall_h_plain"] = sim_time / steady_run * 3600.0;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("plain runs %.2f s and %.2f s, with Catalyst %.2f s (%ld executions of %zu pipelines)\n", a.wall, b.wall,
                c.wall, c.executions, p.string_list("catalyst.pipelines").size());
    std::printf("overhead: total %+.1f %% (incl. %.2f s one-time start); steady %.3f s per execution = %.1f %% of the %.3f s "
                "the run takes per %g s interval\n",
                100.0 * j["overhead_total"].get<double>(), j["catalyst_start_s"].get<double>(), per_execution,
                100.0 * j["overhead_steady"].get<double>(), j["plain_seconds_per_interval"].get<double>(),
                p.real("catalyst.interval"));
  }
  return kExitOk;
#endif
}

}  // namespace demvof::app
