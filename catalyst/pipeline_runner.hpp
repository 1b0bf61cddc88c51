#pragma once
// The Catalyst processor on a thread of its own. ParaView's Python, its pipelines and
// their OpenGL contexts all live on that one thread, from initialisation to finalisation;
// the simulation hands it snapshots (VTK objects the solver no longer touches). In the
// asynchronous mode the simulation goes on while the pipelines render the last snapshot
// and only waits when the next one is due before they are done; in the synchronous mode
// (Catalyst Live, where a pause in ParaView must hold the run where it is) it waits for
// each execution.
#include <vtkDataObject.h>
#include <vtkSmartPointer.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace demvof::catalyst {

/// One execution's input: the channels by name, with the time and step they show.
struct Snapshot {
  double time = 0.0;
  long step = 0;
  std::map<std::string, vtkSmartPointer<vtkDataObject>> channels;
};

class PipelineRunner {
 public:
  /// Starts the thread, initialises Catalyst in `working_dir` and loads the scripts
  /// there; throws InputError naming a script that does not load.
  PipelineRunner(const std::vector<std::string>& scripts, const std::string& working_dir);
  ~PipelineRunner();
  PipelineRunner(const PipelineRunner&) = delete;
  PipelineRunner& operator=(const PipelineRunner&) = delete;

  /// Runs the pipelines on `s` once the previous execution has finished; with
  /// `wait_for_it`, returns when this one has. False when an execution failed (this one
  /// when waited for, else an earlier one).
  bool execute(Snapshot s, bool wait_for_it);
  /// Waits for the execution in flight; false when it failed.
  bool wait();
  /// Finishes the execution in flight, finalises Catalyst and ends the thread.
  void stop();

  double pipeline_seconds() const;  ///< spent on the thread in the pipelines
  double waited_seconds() const;    ///< the simulation spent waiting for the thread

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace demvof::catalyst
