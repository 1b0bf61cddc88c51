// `demvof bench catalyst`: what in-situ images cost. The case (the demo by default) runs
// to --end three times in one process: without Catalyst, with its [catalyst] pipelines
// writing images every catalyst.interval, and without again. The overhead is the time
// loop's extra wall time over the mean of the two plain loops: what a long run pays.
// The one-time start (Python, ParaView's modules, the first images) and the drain of the
// last images at the end are reported apart. Movies are not made.
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

#include "case/case_loader.hpp"
#include "commands.hpp"
#include "geometry/geometry_modules.hpp"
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
    double wall = 0.0, start = 0.0, loop = 0.0;  // all; set-up and first execution; the time loop
    long executions = 0;
  };
  auto timed_run = [&](bool with_catalyst, const std::string& out) {
    Timing r;
    const auto t0 = Clock::now();
    auto sim = make_simulation(p, out);
    geometry::add_geometry_modules(*sim, p);
    catalyst::CatalystAdaptor* adaptor = nullptr;
    if (with_catalyst) {
      auto settings = catalyst::make_settings(p, true, "", {}, out);
      settings.movie = false;  // ffmpeg's time is not the adaptor's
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
    // the loop: from the first step to the last, without the drain of the last images
    r.loop = r.wall - r.start - (adaptor ? adaptor->finish_seconds() : 0.0);
    if (adaptor) r.executions = adaptor->executions();
    return r;
  };
  std::fprintf(stderr, "bench catalyst: %s to t = %g s, %d threads, images every %g s (in %s)\n", case_file.c_str(), end,
               max_threads(), p.real("catalyst.interval"), scratch.c_str());
  const Timing a = timed_run(false, scratch + "/plain-1");
  const Timing c = timed_run(true, scratch + "/catalyst");
  const Timing b = timed_run(false, scratch + "/plain-2");
  const double plain = 0.5 * (a.wall + b.wall), plain_start = 0.5 * (a.start + b.start), plain_loop = 0.5 * (a.loop + b.loop);
  nlohmann::json j;
  j["name"] = "catalyst";
  j["case"] = case_file;
  j["simulated_s"] = end;
  j["threads"] = max_threads();
  j["interval_s"] = p.real("catalyst.interval");
  j["pipelines"] = p.string_list("catalyst.pipelines");
  j["executions"] = c.executions;
  j["wall_plain_s"] = {a.wall, b.wall};
  j["wall_catalyst_s"] = c.wall;
  j["loop_plain_s"] = {a.loop, b.loop};
  j["loop_catalyst_s"] = c.loop;
  // what a long run pays: the time loop with images against the loop without
  j["overhead_loop"] = (c.loop - plain_loop) / plain_loop;
  j["overhead_total"] = (c.wall - plain) / plain;
  j["catalyst_start_s"] = c.start - plain_start;
  j["catalyst_finish_s"] = c.wall - c.start - c.loop;
  j["plain_seconds_per_interval"] = plain_loop / end * p.real("catalyst.interval");
  j["sim_s_per_wall_h_plain"] = end / plain_loop * 3600.0;
  j["sim_s_per_wall_h_catalyst"] = end / c.loop * 3600.0;
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("plain runs %.2f s and %.2f s, with Catalyst %.2f s (%ld executions of %zu pipelines)\n", a.wall, b.wall,
                c.wall, c.executions, p.string_list("catalyst.pipelines").size());
    std::printf("time loop: plain %.2f s and %.2f s, with Catalyst %.2f s: overhead %+.1f %% (%.3g against %.3g simulated s "
                "per wall hour)\n",
                a.loop, b.loop, c.loop, 100.0 * j["overhead_loop"].get<double>(), j["sim_s_per_wall_h_catalyst"].get<double>(),
                j["sim_s_per_wall_h_plain"].get<double>());
    std::printf("whole run: overhead %+.1f %%, of it %.2f s one-time start (Python, ParaView, first images) and %.2f s for "
                "the last images at the end\n",
                100.0 * j["overhead_total"].get<double>(), j["catalyst_start_s"].get<double>(), j["catalyst_finish_s"].get<double>());
  }
  return kExitOk;
#endif
}

}  // namespace demvof::app
