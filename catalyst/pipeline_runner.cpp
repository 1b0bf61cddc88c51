#include "catalyst/pipeline_runner.hpp"

#include <vtkCPDataDescription.h>
#include <vtkCPInputDataDescription.h>
#include <vtkCPProcessor.h>
#include <vtkCPPythonPipeline.h>
#include <vtkImageData.h>

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "common/error.hpp"
#include "common/timer.hpp"

namespace demvof::catalyst {

struct PipelineRunner::Impl {
  std::thread thread;
  std::mutex m;
  std::condition_variable cv;
  std::optional<Snapshot> job;  // waiting for the thread
  bool busy = false;            // a job is being run
  bool quit = false;
  bool ok = true;               // every execution so far succeeded
  std::string init_error, init_error_file;
  bool init_done = false;
  double pipeline_seconds = 0.0, waited_seconds = 0.0;
  vtkSmartPointer<vtkCPProcessor> processor;

  void run(const std::vector<std::string>& scripts, const std::string& working_dir);
  bool run_pipelines(const Snapshot& s);
};

bool PipelineRunner::Impl::run_pipelines(const Snapshot& s) {
  auto desc = vtkSmartPointer<vtkCPDataDescription>::New();
  for (const auto& [name, data] : s.channels) desc->AddInput(name.c_str());
  desc->SetTimeData(s.time, s.step);
  if (processor->RequestDataDescription(desc) == 0) return true;  // nothing due
  for (const auto& [name, data] : s.channels) {
    vtkCPInputDataDescription* in = desc->GetInputDescriptionByName(name.c_str());
    if (!in->GetIfGridIsNecessary()) continue;
    in->SetGrid(data);
    if (auto* img = vtkImageData::SafeDownCast(data)) {
      int ext[6];
      img->GetExtent(ext);
      in->SetWholeExtent(ext);
    }
  }
  return processor->CoProcess(desc) != 0;
}

void PipelineRunner::Impl::run(const std::vector<std::string>& scripts, const std::string& working_dir) {
  // initialisation: Python and the scripts, on this thread
  std::string error, error_file;
  processor = vtkSmartPointer<vtkCPProcessor>::New();
  // relative output paths of every script (a saved state's "datasets/") land in working_dir
  if (!processor->Initialize(working_dir.c_str())) error = "Catalyst failed to initialise";
  for (const auto& script : scripts) {
    if (!error.empty()) break;
    auto pipeline = vtkCPPythonPipeline::CreateAndInitializePipeline(script.c_str(), 2);
    if (!pipeline) error = "Catalyst could not load this pipeline script (its Python error is printed above)", error_file = script;
    else processor->AddPipeline(pipeline);
  }
  {
    std::lock_guard<std::mutex> l(m);
    init_error = error;
    init_error_file = error_file;
    init_done = true;
  }
  cv.notify_all();
  if (!error.empty()) {
    processor->Finalize();
    processor = nullptr;
    return;
  }
  for (;;) {
    Snapshot s;
    {
      std::unique_lock<std::mutex> l(m);
      cv.wait(l, [&] { return job.has_value() || quit; });
      if (!job) break;  // quit, nothing left
      s = std::move(*job);
      job.reset();
      busy = true;
    }
    const auto t0 = Clock::now();
    const bool done = run_pipelines(s);
    s.channels.clear();  // release the snapshot on this thread
    {
      std::lock_guard<std::mutex> l(m);
      pipeline_seconds += seconds_since(t0);
      ok = ok && done;
      busy = false;
    }
    cv.notify_all();
  }
  processor->Finalize();
  processor = nullptr;
}

PipelineRunner::PipelineRunner(const std::vector<std::string>& scripts, const std::string& working_dir)
    : impl_(std::make_unique<Impl>()) {  impl_->thread = std::thread([this, scripts, working_dir] { impl_->run(scripts, working_dir); });
  std::unique_lock<std::mutex> l(impl_->m);
  impl_->cv.wait(l, [&] { return impl_->init_done; });
  if (!impl_->init_error.empty()) {
    l.unlock();
    impl_->thread.join();
    throw InputError(impl_->init_error_file, 0, "", impl_->init_error);
  }
}

PipelineRunner::~PipelineRunner() { stop(); }

bool PipelineRunner::execute(Snapshot s, bool wait_for_it) {
  const auto t0 = Clock::now();
  std::unique_lock<std::mutex> l(impl_->m);
  // one snapshot in flight at most: the next waits for the pipelines to be free
  impl_->cv.wait(l, [&] { return !impl_->busy && !impl_->job; });
  impl_->job = std::move(s);
  impl_->cv.notify_all();
  if (wait_for_it) impl_->cv.wait(l, [&] { return !impl_->busy && !impl_->job; });
  impl_->waited_seconds += seconds_since(t0);
  return impl_->ok;
}

bool PipelineRunner::wait() {
  const auto t0 = Clock::now();
  std::unique_lock<std::mutex> l(impl_->m);
  impl_->cv.wait(l, [&] { return !impl_->busy && !impl_->job; });
  impl_->waited_seconds += seconds_since(t0);
  return impl_->ok;
}

void PipelineRunner::stop() {
  if (!impl_->thread.joinable()) return;
  {
    std::unique_lock<std::mutex> l(impl_->m);
    impl_->cv.wait(l, [&] { return !impl_->busy && !impl_->job; });
    impl_->quit = true;
  }
  impl_->cv.notify_all();
  impl_->thread.join();
}

double PipelineRunner::pipeline_seconds() const {
  std::lock_guard<std::mutex> l(impl_->m);
  return impl_->pipeline_seconds;
}

double PipelineRunner::waited_seconds() const {
  std::lock_guard<std::mutex> l(impl_->m);
  return impl_->waited_seconds;
}

}  // namespace demvof::catalyst
