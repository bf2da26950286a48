#pragma once
// The batch job: a manifest's scenes through the chosen stages, each stage a `vklabel`
// subcommand in a child process (docs/dataset.md). Local mode runs several scenes at once on one
// machine, on one or several devices (Scheduler); Slurm mode (slurm.h) submits one array task per scene. Both run a scene
// through runSceneTask, which skips stages with a .done marker (batch_state.h), so a re-run after
// a kill or failure redoes only what is missing.
#include <functional>
#include <string>
#include <vector>

#include "core/batch/batch_state.h"
#include "core/batch/devices.h"
#include "core/batch/scheduler.h"

namespace vklabel::batch {

struct BatchOptions {
  std::string manifest;
  std::string stages = "render,dataset";
  std::string state_dir;    // empty: defaultStateDir(manifest)
  std::string dataset_out;  // empty: the manifest's `output:` (needed by the dataset stage)
  std::string vklabel;      // the executable the workers run (absolute)
  std::string device;       // --device for the workers
};

// Reads the manifest and checks the stages and every input they need before anything runs.
BatchPlan makePlan(const BatchOptions& options);

// Scene `index`'s per-scene stages in order, each as a child whose output goes to this process's
// stdout/stderr (the task's log). Marks running / done / failed; returns 0 or the failed stage's status.
int runSceneTask(const BatchPlan& plan, int index);
// The stages over the whole manifest (dataset), with output to `log` (empty: inherited).
int runManifestStages(const BatchPlan& plan, const std::string& log);

// One worker's scene (or the dataset stage) starting or ending, for progress.
struct WorkerEvent {
  UnitStatus unit;     // name, index, log
  int device = -1;     // index into runLocal's devices; -1: the dataset stage, run by the batch itself
  int attempt = 1;     // 2: the scene failed on another device before
  int status = 0;      // finished: the exit status
  double seconds = 0;  // finished: how long it ran
  SceneOutcome outcome = SceneOutcome::Done;  // finished: Retry = waits for another device
};

struct BatchObserver {
  std::function<void(const WorkerEvent&)> started;
  std::function<void(const WorkerEvent&)> finished;
};

struct BatchResult {
  int scenes_run = 0, scenes_failed = 0, scenes_skipped = 0;  // skipped: every stage done already
  int scenes_retried = 0;  // failed on one device, run again on another
  bool manifest_stages_run = false;
  int manifest_stages_status = 0;
  int interrupted_by = 0;  // SIGINT / SIGTERM that stopped the batch (its running scenes count as failed)
  std::vector<DeviceTally> devices;  // per entry of runLocal's devices
};

// Local mode: `jobs` scene tasks at a time on each of `devices` (`vklabel batch task --device D`
// processes, each with its log STATE/logs/scene-I.log; Scheduler hands the scenes out), then the
// dataset stage once every scene succeeded. A device with an empty device_arg is the plan's
// device. SIGINT / SIGTERM stop it: the running workers' process groups get SIGTERM (their
// stages save and exit), and are waited for; a re-run redoes what they did not finish.
BatchResult runLocal(const BatchPlan& plan, int jobs, const std::vector<WorkerDevice>& devices,
                     const BatchObserver& observer = {});

// The arguments of `vklabel batch task` for scene `index` (-1: the manifest's stages), as local
// workers and Slurm array tasks run it.
std::vector<std::string> taskCommand(const BatchPlan& plan, int index, const std::string& device);

}  // namespace vklabel::batch
