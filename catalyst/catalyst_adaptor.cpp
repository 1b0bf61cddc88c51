#include "catalyst/catalyst_adaptor.hpp"

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkLogger.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "case/schema.hpp"
#include "catalyst/movie.hpp"
#include "catalyst/pipeline_runner.hpp"
#include "catalyst/state_to_vtk.hpp"
#include "common/error.hpp"
#include "common/timer.hpp"
#include "solver/simulation.hpp"

#ifndef DEMVOF_PIPELINE_SOURCE_DIR
#define DEMVOF_PIPELINE_SOURCE_DIR ""
#endif

namespace demvof::catalyst {

namespace fs = std::filesystem;

namespace {

vtkSmartPointer<vtkDoubleArray> scalar(const std::string& name, double v) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfTuples(1);
  a->SetValue(0, v);
  return a;
}

/// A path from the case file: relative to the case file's folder.
std::string case_relative(const CaseParameters& p, const std::string& key, const std::string& path) {
  fs::path f = path;
  const std::string& file = p.origin(key).file;
  if (f.is_relative() && !file.empty()) f = fs::path(file).parent_path() / f;
  if (!fs::exists(f)) p.fail(key, "no such Catalyst script: " + f.string() + " (a relative path is relative to the case file)");
  return fs::absolute(f).lexically_normal().string();
}

}  // namespace

void read_history(const std::string& csv, double t_restart, double interval, std::vector<double>& times,
                  std::map<std::string, std::vector<double>>& series) {
  std::ifstream in(csv);
  std::string line;
  if (!std::getline(in, line)) return;
  std::vector<std::string> names;
  {
    std::stringstream h(line);
    for (std::string n; std::getline(h, n, ',');) names.push_back(n);
  }
  double next = 0.0;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::vector<double> v;
    for (std::string c; std::getline(ls, c, ',');) v.push_back(std::strtod(c.c_str(), nullptr));
    if (v.size() != names.size() || v[0] >= t_restart - 1e-12 * std::max(1.0, t_restart)) continue;
    if (v[0] < next - 1e-9 * interval) continue;  // one row per interval
    next = (std::floor(v[0] / interval + 1e-9) + 1.0) * interval;
    times.push_back(v[0]);
    for (std::size_t c = 2; c < names.size(); ++c) series[names[c]].push_back(v[c]);
  }
  for (auto& [name, v] : series) v.resize(times.size(), NAN);
}

std::string pipeline_dir() {
  if (const char* env = std::getenv("DEMVOF_PIPELINES"); env && *env) return env;
  return DEMVOF_PIPELINE_SOURCE_DIR;
}

CatalystSettings make_settings(const CaseParameters& p, bool images, const std::string& live_url,
                               const std::vector<std::string>& extra_scripts, const std::string& out_dir) {
  CatalystSettings s;
  s.interval = p.real("catalyst.interval");
  s.image_width = static_cast<int>(p.integer("catalyst.image_width"));
  s.image_height = static_cast<int>(p.integer("catalyst.image_height"));
  s.extract_interval = p.real("catalyst.extract_interval");
  s.movie = images && p.boolean("catalyst.movie");
  s.live_url = live_url;
  s.out_dir = fs::absolute(out_dir).lexically_normal().string();
  const fs::path dir = pipeline_dir();
  auto builtin = [&](const std::string& name) {
    const fs::path f = dir / (name + ".py");
    if (!fs::exists(f))
      throw IoError("the built-in Catalyst pipeline " + f.string() + " is missing; set DEMVOF_PIPELINES to the folder of catalyst/pipelines");
    return f.string();
  };
  if (images) {
    for (const auto& name : p.string_list("catalyst.pipelines")) s.scripts.push_back(builtin(name));
    for (const auto& f : p.string_list("catalyst.scripts")) s.scripts.push_back(case_relative(p, "catalyst.scripts", f));
  }
  for (const auto& f : extra_scripts) {
    if (!fs::exists(f)) throw InputError("", 0, "--catalyst", "no such script: " + f);
    s.scripts.push_back(fs::absolute(f).lexically_normal().string());
  }
  s.renders = !s.scripts.empty();
  if (!live_url.empty()) s.scripts.push_back(builtin("live"));
  s.asynchronous = live_url.empty();
  return s;
}

struct CatalystAdaptor::Impl {
  std::unique_ptr<PipelineRunner> runner;
  // history channel: one row per execution
  std::vector<double> times;
  std::map<std::string, std::vector<double>> series;
  double build_seconds = 0.0;  // VTK data from the state, on the simulation's thread
};

CatalystAdaptor::CatalystAdaptor(CatalystSettings settings) : impl_(std::make_unique<Impl>()), settings_(std::move(settings)) {}

CatalystAdaptor::~CatalystAdaptor() = default;

void CatalystAdaptor::on_start(const Simulation& sim) {
  fs::create_directories(settings_.out_dir);
  // the built-in pipelines read their settings from here (a user script ignores them)
  std::ostringstream o;
  o.precision(17);
  o << "{\"image_width\": " << settings_.image_width << ", \"image_height\": " << settings_.image_height
    << ", \"extract_interval\": " << settings_.extract_interval << ", \"interval\": " << settings_.interval
    << ", \"out_dir\": \"" << settings_.out_dir << "\", \"live_url\": \"" << settings_.live_url << "\", \"case\": \""
    << sim.parameters().string("case.name") << "\"}";
  setenv("DEMVOF_CATALYST", o.str().c_str(), 1);
  // ParaView's warnings (time-step notes of the producers, string-formatter notes) would
  // bury the run's own lines; errors, Python tracebacks included, still print
  if (!std::getenv("DEMVOF_CATALYST_VERBOSE")) vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_ERROR);
  impl_->runner = std::make_unique<PipelineRunner>(settings_.scripts, settings_.out_dir);
  next_time_ = sim.state().time;
  if (sim.state().step > 0)
    read_history(sim.out_dir() + "/timeseries.csv", sim.state().time, settings_.interval, impl_->times, impl_->series);
  // a script that fails on the first data stops the run before it starts
  if (!execute(sim, sim.compute_diagnostics(), true)) {
    impl_->runner->stop();
    impl_->runner = nullptr;
    std::string names;
    for (const auto& f : settings_.scripts) names += (names.empty() ? "" : ", ") + f;
    throw InputError(names, 0, "", "a Catalyst pipeline failed on the initial state (its Python error is printed above, with the file and line)");
  }
}

double CatalystAdaptor::next_event_time(const Simulation& /*sim*/) const { return next_time_; }

void CatalystAdaptor::on_step(const Simulation& sim, const Diagnostics& /*diag*/) {
  const double t = sim.state().time;
  if (!impl_->runner || t < next_time_ - 1e-12 * std::max(1.0, std::abs(next_time_))) return;
  if (!execute(sim, sim.compute_diagnostics(), !settings_.asynchronous)) stop_after_failure(t);
}

void CatalystAdaptor::stop_after_failure(double t) {
  // the simulation is worth more than its pictures: stop Catalyst, keep running
  std::fprintf(stderr, "catalyst: a pipeline failed by t = %.6g s (error above); in-situ output stops, the run goes on\n", t);
  impl_->runner->stop();
  impl_->runner = nullptr;
  next_time_ = std::numeric_limits<double>::infinity();
}

void CatalystAdaptor::on_finish(const Simulation& sim) {
  if (!impl_->runner) return;
  const auto t0 = Clock::now();
  // the final state, when it is not on the interval
  const double t = sim.state().time;
  bool ok = true;
  if (!impl_->times.empty() && t > impl_->times.back() + 1e-12 * std::max(1.0, std::abs(t)))
    ok = execute(sim, sim.compute_diagnostics(), true);
  ok = impl_->runner->wait() && ok;
  if (!ok) {
    stop_after_failure(t);
    return;
  }
  const double pipelines = impl_->runner->pipeline_seconds(), waited = impl_->runner->waited_seconds();
  impl_->runner->stop();
  impl_->runner = nullptr;
  finish_seconds_ = seconds_since(t0);
  const double n = static_cast<double>(std::max(1L, executions_));
  std::fprintf(stderr, "catalyst: %ld executions of %zu pipeline(s)%s, output in %s\n", executions_, settings_.scripts.size(),
               settings_.asynchronous ? " beside the run" : "", settings_.out_dir.c_str());
  std::fprintf(stderr, "catalyst: per execution %.3f s building the VTK data, %.3f s in the pipelines, %.3f s of it waited for\n",
               impl_->build_seconds / n, pipelines / n, waited / n);
  if (settings_.movie)
    for (const auto& m : assemble_movies(settings_.out_dir + "/images", settings_.out_dir + "/movies", 10.0))
      std::fprintf(stderr, "catalyst: movie %s\n", m.c_str());
}

bool CatalystAdaptor::execute(const Simulation& sim, const Diagnostics& diag, bool wait) {
  const State& state = sim.state();
  const auto t0 = Clock::now();
  // the next execution time on the interval's grid, past the present one
  next_time_ = (std::floor(state.time / settings_.interval + 1e-9) + 1.0) * settings_.interval;
  ++executions_;
  impl_->times.push_back(state.time);
  for (const auto& [name, v] : diag) impl_->series[name].resize(impl_->times.size() - 1, NAN), impl_->series[name].push_back(v);
  for (auto& [name, v] : impl_->series) v.resize(impl_->times.size(), NAN);

  // a snapshot: new VTK objects that the solver does not touch again
  Snapshot s;
  s.time = state.time;
  s.step = state.step;
  auto img = fluid_grid(state);
  vtkFieldData* fd = img->GetFieldData();
  fd->AddArray(scalar("time", state.time));
  fd->AddArray(scalar("step", static_cast<double>(state.step)));
  for (const auto& [name, v] : diag) fd->AddArray(scalar(name, v));
  s.channels["fluid"] = img;
  s.channels["particles"] = state.particles ? particle_points(state.particles()) : particle_points(ParticleView{});
  for (const char* c : {"vessel", "impeller"}) {
    SurfaceView v;
    for (const auto& src : state.surfaces)
      if (src.name == c) v = src.at(state.time);
    s.channels[c] = surface_polydata(v);
  }
  s.channels["history"] = history_polydata(impl_->times, impl_->series);
  impl_->build_seconds += seconds_since(t0);
  return impl_->runner->execute(std::move(s), wait);
}

}  // namespace demvof::catalyst
