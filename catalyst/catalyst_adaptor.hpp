#pragma once
// The ParaView Catalyst adaptor (legacy vtkCPProcessor API, which runs ParaView 5.11's
// version-2 Python scripts). An observer of the run: at every catalyst.interval of
// simulated time it hands the pipelines five channels,
//   fluid      vtkImageData, every output quantity as cell data, the run's diagnostics
//              (time, step, vortex depth, level, RSD, volume drift, ...) as field data
//   particles  vtkPolyData vertices with velocity, diameter, id, band, ...
//   vessel     the vessel wall and baffles (empty without tank geometry)
//   impeller   the impeller and shaft turned to the current angle (empty without one)
//   history    one point per execution with every diagnostic as point data, for charts
// The pipelines run on a thread of their own (pipeline_runner.hpp).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "case/schema.hpp"
#include "solver/observer.hpp"

namespace demvof::catalyst {

struct CatalystSettings {
  std::vector<std::string> scripts;  ///< pipeline scripts (absolute paths), run in this order
  double interval = 0.1;             ///< simulated seconds between executions
  std::string live_url;              ///< HOST:PORT of a ParaView GUI (Catalyst > Connect); empty: none
  std::string out_dir;               ///< images/, extracts/ and a user script's relative paths go here
  int image_width = 1024, image_height = 576;
  double extract_interval = 0.0;     ///< built-in pipelines: VTK extracts every that many s (0: none)
  bool movie = false;                ///< assemble MP4s with ffmpeg at the end
  bool renders = false;              ///< some pipeline draws images (needs an X display)
  /// The pipelines run on their own thread beside the simulation, which waits only when
  /// the next execution is due before they are done. Off with a live link, so that a
  /// pause in ParaView holds the run at the execution it shows.
  bool asynchronous = true;
};

/// On a restart the chart goes on from the start: the history before `t_restart` read
/// from the run's timeseries.csv (columns time, step, then the diagnostics), at most one
/// row per `interval`, appended to `times` and `series`.
void read_history(const std::string& csv, double t_restart, double interval, std::vector<double>& times,
                  std::map<std::string, std::vector<double>>& series);

/// Folder of the built-in pipeline scripts: $DEMVOF_PIPELINES, else the source tree's.
std::string pipeline_dir();

/// Settings of a run from its [catalyst] keys and the command line: `images` runs the
/// case's pipelines and scripts, `extra_scripts` are added, `live_url` adds the live link.
CatalystSettings make_settings(const CaseParameters& p, bool images, const std::string& live_url,
                               const std::vector<std::string>& extra_scripts, const std::string& out_dir);

class CatalystAdaptor : public Observer {
 public:
  explicit CatalystAdaptor(CatalystSettings settings);
  ~CatalystAdaptor() override;
  std::string name() const override { return "catalyst"; }
  void on_start(const Simulation& sim) override;
  void on_step(const Simulation& sim, const Diagnostics& diag) override;
  void on_finish(const Simulation& sim) override;
  double next_event_time(const Simulation& sim) const override;

  /// Executions so far (the initial state counts).
  long executions() const { return executions_; }
  /// Wall time of the end of the run: the last executions drained, Catalyst finalised
  /// (movies not included).
  double finish_seconds() const { return finish_seconds_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CatalystSettings settings_;
  double next_time_ = 0.0;
  long executions_ = 0;
  double finish_seconds_ = 0.0;
  /// Hands a snapshot of the channels to the pipelines (and with `wait`, returns when they
  /// are done); false when an execution failed.
  bool execute(const Simulation& sim, const Diagnostics& diag, bool wait);
  void stop_after_failure(double t);
};

}  // namespace demvof::catalyst
