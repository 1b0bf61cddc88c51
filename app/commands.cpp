#include "commands.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "case/case_loader.hpp"
#include "common/build_info.hpp"
#include "common/error.hpp"
#include "geometry/geometry_modules.hpp"
#include "io/summary_writer.hpp"
#include "solver/case_setup.hpp"
#ifdef DEMVOF_HAVE_CATALYST
#include "catalyst/catalyst_adaptor.hpp"
#include "catalyst/virtual_display.hpp"
#endif

namespace demvof::app {

namespace {

extern "C" void on_signal(int) { request_interrupt(); }

void report_modules(const Simulation& sim) {
  const double wall = sim.wall_seconds();
  std::fprintf(stderr, "wall time %.3f s over %ld steps; per module:\n", wall, sim.steps_this_run());
  for (const auto& [name, e] : sim.timers().entries()) {
    std::fprintf(stderr, "  %-12s %9.3f s  %5.1f %%  (%ld calls)\n", name.c_str(), e.seconds,
                 wall > 0 ? 100.0 * e.seconds / wall : 0.0, e.calls);
    for (const auto& m : sim.modules())
      if (const ModuleTimers* parts = m->part_timers(); parts && m->name() == name)
        for (const auto& [part, pe] : parts->entries())
          std::fprintf(stderr, "    %-22s %9.3f s  %5.1f %%\n", part.c_str(), pe.seconds, wall > 0 ? 100.0 * pe.seconds / wall : 0.0);
  }
  const double cells = static_cast<double>(sim.state().grid.cell_count());
  const double steps = static_cast<double>(sim.steps_this_run());
  const double particles = sim.state().particles ? static_cast<double>(sim.state().particles().count) : 0.0;
  if (wall > 0) {
    std::fprintf(stderr, "throughput %.3g cell-steps/s", cells * steps / wall);
    if (particles > 0) std::fprintf(stderr, ", %.3g particle-steps/s", particles * steps / wall);
    std::fprintf(stderr, ", %.3g simulated s per wall hour\n", (sim.state().time - sim.start_time()) / wall * 3600.0);
  }
}

}  // namespace

int run_case(const RunOptions& o) {
  set_threads(o.threads);
  const bool catalyst = o.images || !o.live_url.empty() || !o.catalyst_scripts.empty();
#ifdef DEMVOF_HAVE_CATALYST
  std::unique_ptr<catalyst::VirtualDisplay> display;  // outlives the simulation and its pipelines
#else
  if (catalyst) {
    std::fprintf(stderr, "demvof: error: --images, --live and --catalyst need a build with DEMVOF_WITH_CATALYST=ON\n");
    return kExitBadInput;
  }
#endif
  std::unique_ptr<Simulation> sim;
  try {
    const CaseParameters p = load_case_file(case_schema(), o.case_file, o.overrides);
    const std::string out = o.out_dir.empty() ? "results/" + p.string("case.name") : o.out_dir;
    sim = make_simulation(p, out);
    geometry::add_geometry_modules(*sim, p);
#ifdef DEMVOF_HAVE_CATALYST
    if (catalyst) {
      auto settings = catalyst::make_settings(p, o.images, o.live_url, o.catalyst_scripts, out);
      if (settings.renders) {
        std::filesystem::create_directories(out);
        display = catalyst::VirtualDisplay::start_if_needed(out + "/xvfb.log");
        if (display)
          std::fprintf(stderr, "catalyst: no DISPLAY set; started a virtual X server (Xvfb %s, Mesa software rendering) for this run\n",
                       display->display().c_str());
      }
      for (const auto& s : settings.scripts) std::fprintf(stderr, "catalyst: pipeline %s\n", s.c_str());
      if (!o.live_url.empty()) std::fprintf(stderr, "catalyst: live link to %s (ParaView: Catalyst > Connect)\n", o.live_url.c_str());
      sim->add_observer(std::make_unique<catalyst::CatalystAdaptor>(std::move(settings)));
    }
#endif
    sim->start(o.restart_file);  // initial conditions first: the header reports what was set up
    std::fprintf(stderr, "%s", describe_run(*sim).c_str());
    std::fprintf(stderr, "threads %d, output to %s\n", max_threads(), out.c_str());
    if (!o.restart_file.empty()) std::fprintf(stderr, "restarted from %s at t = %g s\n", o.restart_file.c_str(), sim->state().time);
  } catch (const InputError& e) {
    std::fprintf(stderr, "demvof: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const IoError& e) {
    std::fprintf(stderr, "demvof: I/O error: %s\n", e.what());
    return kExitBadInput;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunResult r;
  try {
    r = sim->run();
  } catch (const IoError& e) {
    r.status = RunStatus::numerical_failure;
    r.message = std::string("I/O error: ") + e.what();
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  const std::string summary = sim->out_dir() + "/summary.json";
  io::write_summary(summary, *sim, r);
  report_modules(*sim);
  switch (r.status) {
    case RunStatus::completed:
      if (!r.message.empty()) std::fprintf(stderr, "demvof: %s; continue with --restart %s\n", r.message.c_str(), r.checkpoint.c_str());
      std::fprintf(stderr, "demvof: done at t = %.6g s; summary in %s\n", sim->state().time, summary.c_str());
      return kExitOk;
    case RunStatus::interrupted:
      std::fprintf(stderr, "demvof: %s\ndemvof: continue with: demvof run %s --restart %s\n", r.message.c_str(),
                   o.case_file.c_str(), r.checkpoint.c_str());
      return kExitInterrupted;
    case RunStatus::numerical_failure:
      std::fprintf(stderr, "demvof: error: %s\n", r.message.c_str());
      return kExitNumerical;
  }
  return kExitNumerical;
}

int validate_case(const std::string& case_file, const std::vector<std::string>& overrides) {
  try {
    const CaseParameters p = load_case_file(case_schema(), case_file, overrides);
    for (const auto& [key, v] : p.values()) {
      const Origin& org = p.origin(key);
      std::printf("%-28s = %-30s # %s\n", key.c_str(), value_to_string(v).c_str(),
                  org.from_default ? "default" : (org.file + (org.line ? ":" + std::to_string(org.line) : "")).c_str());
    }
    std::fprintf(stderr, "demvof: %s is valid\n", case_file.c_str());
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "demvof: error: %s\n", e.what());
    return kExitBadInput;
  }
}

int print_info() {
  for (const auto& [k, v] : build_info()) std::printf("%-14s %s\n", k.c_str(), v.c_str());
  return kExitOk;
}

int print_schema(bool markdown) {
  const Schema& s = case_schema();
  if (markdown) {
    std::cout << s.markdown();
    return kExitOk;
  }
  for (const auto& k : s.keys())
    std::printf("%-28s %-20s %-8s %s\n", k.key.c_str(), type_name(k.type).c_str(), si_unit(k.dim).c_str(),
                k.description.c_str());
  return kExitOk;
}

}  // namespace demvof::app
