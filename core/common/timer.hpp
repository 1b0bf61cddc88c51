#pragma once
// Wall-time accounting per module: the run summary reports where the time went.
#include <chrono>
#include <ctime>
#include <map>
#include <string>

namespace demvof {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// CPU seconds this process has used, all threads together.
inline double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Accumulates wall seconds and call counts under a name ("vof", "output", ...).
class ModuleTimers {
 public:
  void add(const std::string& name, double seconds) {
    auto& e = entries_[name];
    e.seconds += seconds;
    e.calls += 1;
  }
  struct Entry {
    double seconds = 0.0;
    long calls = 0;
  };
  const std::map<std::string, Entry>& entries() const { return entries_; }
  double total() const {
    double s = 0.0;
    for (const auto& kv : entries_) s += kv.second.seconds;
    return s;
  }

 private:
  std::map<std::string, Entry> entries_;
};

/// RAII scope that charges its lifetime to one module.
class ScopedTimer {
 public:
  ScopedTimer(ModuleTimers& timers, std::string name)
      : timers_(timers), name_(std::move(name)), t0_(Clock::now()) {}
  ~ScopedTimer() { timers_.add(name_, seconds_since(t0_)); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  ModuleTimers& timers_;
  std::string name_;
  Clock::time_point t0_;
};

}  // namespace demvof
