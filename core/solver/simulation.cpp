#include "solver/simulation.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/error.hpp"
#include "io/checkpoint.hpp"

namespace demvof {

namespace {
std::atomic<bool> g_interrupt{false};

// Times closer than this (relative) are the same event time; avoids a sliver step.
double time_tolerance(double t) { return 1e-12 * std::max(1.0, std::abs(t)); }

std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}
}  // namespace

void request_interrupt() { g_interrupt.store(true); }
bool interrupt_requested() { return g_interrupt.load(); }
void clear_interrupt() { g_interrupt.store(false); }

Simulation::Simulation(CaseParameters params, Grid grid, RunControl control, std::string out_dir)
    : params_(std::move(params)), control_(control), out_dir_(std::move(out_dir)) {
  state_.grid = std::move(grid);
}

void Simulation::add_module(std::unique_ptr<Module> m) { modules_.push_back(std::move(m)); }
void Simulation::add_observer(std::unique_ptr<Observer> o) { observers_.push_back(std::move(o)); }

void Simulation::start(const std::string& restart_file) {
  std::filesystem::create_directories(out_dir_);
  for (auto& m : modules_) m->setup(state_);
  const bool restart = !restart_file.empty();
  if (!restart) {
    ScopedTimer t(timers_, "initialize");
    for (auto& m : modules_) m->initialize(state_);
  } else {
    std::map<std::string, io::ModuleCheckpoint> saved;
    const io::CheckpointHeader h = io::read_checkpoint(restart_file, state_, saved);
    state_.time = h.time;
    state_.step = h.step;
    output_count_ = h.output_count;
    checkpoint_count_ = h.checkpoint_count;
    last_dt_ = h.last_dt;
    for (auto& m : modules_) {
      auto it = saved.find(m->name());
      if (it == saved.end()) {
        m->restore_scalars({});
        m->restore_arrays({});
      } else {
        m->restore_scalars(it->second.scalars);
        m->restore_arrays(it->second.arrays);
      }
    }
  }
  // every scheduled key must have an owner; on a restart the changes already due apply again
  for (const auto& c : control_.schedule) {
    bool owned = false;
    for (const auto& m : modules_) owned = owned || m->accepts_change(c.key);
    if (!owned)
      throw InputError(params_.file(), params_.origin("schedule.changes").line, "schedule.changes",
                       c.key + " is scheduled but no active module uses it");
  }
  apply_due_changes(false);
  for (auto& m : modules_) m->prepare(state_);
  first_step_ = state_.step;
  first_time_ = state_.time;
  wall_start_ = Clock::now();
  last_progress_ = wall_start_;
  last_diag_ = compute_diagnostics();
  for (auto& o : observers_) o->on_start(*this);
  if (!restart) {
    emit_output();
    write_checkpoint("checkpoint.h5");
    ++checkpoint_count_;
  }
}

double Simulation::next_change_time() const {
  return next_change_ < control_.schedule.size() ? control_.schedule[next_change_].time
                                                 : std::numeric_limits<double>::infinity();
}

void Simulation::apply_due_changes(bool announce) {
  while (next_change_ < control_.schedule.size()) {
    const ScheduledChange& c = control_.schedule[next_change_];
    if (c.time > state_.time + time_tolerance(c.time)) break;
    for (auto& m : modules_)
      if (m->accepts_change(c.key)) m->apply_change(c.key, c.value);
    if (announce) std::printf("[demvof] t = %g s: schedule sets %s = %g\n", state_.time, c.key.c_str(), c.value);
    ++next_change_;
  }
}

double Simulation::next_output_time() const {
  if (control_.output_interval <= 0.0) return control_.end_time;
  return std::min(static_cast<double>(output_count_) * control_.output_interval, control_.end_time);
}

double Simulation::next_checkpoint_time() const {
  double interval = control_.checkpoint_interval > 0.0 ? control_.checkpoint_interval : control_.output_interval;
  if (interval <= 0.0) return control_.end_time;
  return std::min(static_cast<double>(checkpoint_count_) * interval, control_.end_time);
}

double Simulation::advance_one_step() {
  for (auto& m : modules_) m->begin_step(state_);

  // 1. Time step: the tightest module bound, the user's limits, then clipped so that
  //    output, checkpoint and end times are hit exactly.
  TimeStepBound bound;
  bound.reason = "no limit";
  for (const auto& m : modules_) {
    const TimeStepBound b = m->time_step_bound(state_);
    if (b.target < bound.target) bound.target = b.target, bound.reason = b.reason;
    bound.safe = std::min(bound.safe, b.safe);
  }
  double dt = bound.target;
  std::string reason = bound.reason;
  if (control_.dt_max < dt) dt = control_.dt_max, reason = "time.dt_max";
  if (control_.dt_fixed) {
    dt = *control_.dt_fixed;
    reason = "time.dt_fixed";
    if (dt > bound.safe * (1.0 + 1e-12)) {
      std::ostringstream m;
      m.precision(6);
      m << "time.dt_fixed = " << dt << " s is above the stable bound " << bound.safe << " s (" << bound.reason
        << ") at t = " << state_.time << " s; lower time.dt_fixed or remove it to let the step adapt";
      throw NumericalError(m.str());
    }
  }
  // Only events still ahead count (a caller stepping without run() emits no output).
  double t_event = control_.end_time;
  std::vector<double> events{next_output_time(), next_checkpoint_time(), next_change_time()};
  for (const auto& o : observers_) events.push_back(o->next_event_time(*this));
  for (double t : events)
    if (std::isfinite(t) && t > state_.time + time_tolerance(t)) t_event = std::min(t_event, t);
  bool hits_event = false;
  if (t_event > state_.time && state_.time + dt >= t_event - time_tolerance(t_event)) {
    dt = t_event - state_.time;
    hits_event = true;
  } else if (!control_.dt_fixed && t_event > state_.time && state_.time + 2.0 * dt > t_event) {
    // one full step would leave a sliver before the event: two equal steps instead, so
    // that no step is shorter than half the bound (a fixed step stays as it is asked)
    dt = 0.5 * (t_event - state_.time);
    reason = "next event in two steps";
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    std::ostringstream m;
    m << "time step " << dt << " s is not positive and finite at t = " << state_.time << " s (" << reason << ")";
    throw NumericalError(m.str());
  }

  // 2. The modules, in registration order (flow, then transport, ...).
  const double t0 = state_.time;
  for (auto& m : modules_) {
    ScopedTimer t(timers_, m->name());
    const double sub = m->substep_bound(state_);
    const long n = std::isfinite(sub) && sub > 0.0 ? std::max(1L, static_cast<long>(std::ceil(dt / sub * (1.0 - 1e-12)))) : 1L;
    const double h = dt / static_cast<double>(n);
    for (long s = 0; s < n; ++s) {
      state_.time = t0 + static_cast<double>(s) * h;
      m->advance(state_, h);
    }
    state_.time = t0;
    if (n > 1) substeps_[m->name()] = std::max(substeps_[m->name()], n);
  }
  state_.time = hits_event ? t_event : state_.time + dt;
  ++state_.step;
  apply_due_changes(true);
  last_dt_ = dt;
  last_dt_reason_ = hits_event ? "output time" : reason;

  // 3. Failure is detected, not hidden.
  {
    ScopedTimer t(timers_, "checks");
    check_finite();
  }
  return dt;
}

void Simulation::check_finite() const {
  const Grid& g = state_.grid;
  for (const auto& e : state_.fields.entries()) {
    const auto& d = e.data;
    long bad = -1;
    const long n = static_cast<long>(d.size());
#pragma omp parallel for reduction(max : bad)
    for (long i = 0; i < n; ++i)
      if (!std::isfinite(d[static_cast<std::size_t>(i)])) bad = std::max(bad, i);
    if (bad >= 0) {
      const long sx = g.stride(1), sxy = g.stride(2);
      const long k = bad / sxy - g.ghost(), j = (bad % sxy) / sx - g.ghost(), i = bad % sx - g.ghost();
      std::ostringstream m;
      m << "non-finite value in field '" << e.name << "' at cell (" << i << ", " << j << ", " << k << ") after step "
        << state_.step << ", t = " << state_.time << " s";
      throw NumericalError(m.str());
    }
  }
}

Diagnostics Simulation::compute_diagnostics() const {
  Diagnostics d;
  for (const auto& m : modules_) m->diagnostics(state_, d);
  return d;
}

void Simulation::emit_output() {
  ScopedTimer t(timers_, "output");
  for (auto& o : observers_) o->on_output(*this, last_diag_);
  ++output_count_;
}

std::string Simulation::write_checkpoint(const std::string& file_name) {
  ScopedTimer t(timers_, "checkpoint");
  io::CheckpointHeader h;
  h.time = state_.time;
  h.step = state_.step;
  h.output_count = output_count_;
  h.checkpoint_count = checkpoint_count_;
  h.last_dt = last_dt_;
  h.case_file = params_.file();
  h.case_text = params_.source_text;
  for (const auto& o : params_.overrides) h.overrides += o + "\n";
  std::map<std::string, io::ModuleCheckpoint> saved;
  for (const auto& m : modules_) saved[m->name()] = {m->checkpoint_scalars(), m->checkpoint_arrays()};
  const std::string path = out_dir_ + "/" + file_name;
  io::write_checkpoint(path, h, state_, saved);
  return path;
}

void Simulation::print_progress(bool force) {
  const double since = seconds_since(last_progress_);
  if (!force && since < control_.progress_interval_s) return;
  last_progress_ = Clock::now();
  const double wall = wall_seconds();
  const double done = state_.time - first_time_;
  const double rate = wall > 0 ? done / wall : 0.0;
  const double eta = rate > 0 ? (control_.end_time - state_.time) / rate : NAN;
  std::fprintf(stderr, "[demvof] t = %.6g / %.6g s (%5.1f %%)  step %ld  dt %.3g s (%s)  %.1f steps/s  ETA %s\n",
               state_.time, control_.end_time, 100.0 * state_.time / control_.end_time, state_.step, last_dt_,
               last_dt_reason_.c_str(), wall > 0 ? static_cast<double>(steps_this_run()) / wall : 0.0, fmt_duration(eta).c_str());
}

RunResult Simulation::run() {
  RunResult r;
  try {
    while (state_.time < control_.end_time - time_tolerance(control_.end_time)) {
      if (steps_this_run() >= control_.max_steps) {
        r.checkpoint = write_checkpoint("checkpoint.h5");
        r.message = "stopped after time.max_steps = " + std::to_string(control_.max_steps) + " steps";
        break;
      }
      advance_one_step();
      // Diagnostics only where they are written: time-series rows and outputs.
      const bool output_due = state_.time >= next_output_time() - time_tolerance(next_output_time());
      if (output_due || state_.step % control_.timeseries_every == 0) {
        ScopedTimer t(timers_, "diagnostics");
        last_diag_ = compute_diagnostics();
      }
      for (auto& o : observers_) {
        ScopedTimer t(timers_, o->name());
        o->on_step(*this, last_diag_);
      }
      if (output_due) emit_output();
      if (state_.time >= next_checkpoint_time() - time_tolerance(next_checkpoint_time())) {
        write_checkpoint("checkpoint.h5");
        ++checkpoint_count_;
      }
      print_progress(false);
      if (interrupt_requested()) {
        r.status = RunStatus::interrupted;
        r.checkpoint = write_checkpoint("checkpoint.h5");
        std::ostringstream m;
        m << "interrupted at t = " << state_.time << " s, step " << state_.step << "; checkpoint written to "
          << r.checkpoint;
        r.message = m.str();
        break;
      }
    }
  } catch (const NumericalError& e) {
    r.status = RunStatus::numerical_failure;
    r.checkpoint = write_checkpoint("checkpoint-failed.h5");
    std::ostringstream m;
    m << "numerical failure: " << e.what() << "; the failed state is in " << r.checkpoint
      << ", the last good checkpoint is " << out_dir_ << "/checkpoint.h5";
    r.message = m.str();
  }
  print_progress(true);
  for (auto& o : observers_) o->on_finish(*this);
  return r;
}

}  // namespace demvof
