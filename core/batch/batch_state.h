#pragma once
// A batch's state on disk (docs/dataset.md), beside the manifest unless --state says otherwise:
//   STATE/stages                          the stages of the last batch run ("fuse,render,dataset")
//   STATE/logs/scene-I.log                all output of scene I's task (I = manifest index)
//   STATE/logs/dataset.log                the dataset stage's output
//   STATE/markers/NAME/STAGE.done         stage finished with status 0: "done [on device D] in S s"
//   STATE/markers/NAME/STAGE.failed       "status N [on device D]" of the stage that failed
//   STATE/markers/NAME/running            "host pid stage [device]" while a task runs
//   STATE/markers/.dataset/...            the same for the dataset stage
// A killed task leaves `running` with a process that is gone and no .done for its stage, so a
// re-run redoes exactly that stage and the ones after it.
#include <string>
#include <vector>

#include "core/batch/stages.h"
#include "core/dataset/manifest.h"

namespace vklabel::batch {

// Everything a batch run or its status needs, from the manifest and the options.
struct BatchPlan {
  dataset::Manifest manifest;
  std::vector<const Stage*> stages;  // table order
  std::string state_dir;             // absolute
  std::string dataset_out;           // absolute; the dataset stage's folder
  std::string vklabel;               // the vklabel executable the workers run
  std::string device;                // --device for the workers; empty = their default
};

// Marker folder of the stages over the whole manifest; scene names never start with '.'.
inline constexpr const char* kDatasetUnit = ".dataset";

// STATE default: MANIFEST without its extension + ".batch" (kitchen.yaml -> kitchen.batch/).
std::string defaultStateDir(const std::string& manifest);

class BatchState {
 public:
  explicit BatchState(std::string state_dir) : dir_(std::move(state_dir)) {}
  const std::string& dir() const { return dir_; }
  std::string sceneLog(int index) const;
  std::string datasetLog() const;
  // `unit`: a scene's name, or kDatasetUnit for the stages over the whole manifest.
  bool done(const std::string& unit, const std::string& stage) const;
  // This process, running `stage` on `device` (its --device; empty: the default one).
  void markRunning(const std::string& unit, const std::string& stage, const std::string& device = "") const;
  // `device`: the stage's --device (empty: the default one); `seconds`: how long it ran.
  void markDone(const std::string& unit, const std::string& stage, const std::string& device = "",
                double seconds = 0) const;
  void markFailed(const std::string& unit, const std::string& stage, int status, const std::string& device = "") const;
  void clearRunning(const std::string& unit) const;
  void clearDone(const std::string& unit, const std::string& stage) const;
  void saveStages(const std::vector<const Stage*>& stages) const;
  std::string savedStages() const;  // empty when no batch ran here

 private:
  std::string marker(const std::string& unit, const std::string& name) const;
  std::string dir_;
};

enum class UnitState { Pending, Running, Done, Failed };
const char* unitStateName(UnitState s);  // "pending", "running", "done", "failed"

struct UnitStatus {
  std::string name;  // scene name, or "dataset"
  int index = -1;    // manifest index; -1 for the dataset stage
  UnitState state = UnitState::Pending;
  std::string detail;  // e.g. "render failed with status 1", "fuse running on host (pid 12, device 1)"
  std::string log;
  std::string device;     // where it runs, failed, or ran its last stage (empty: not recorded)
  double seconds = 0;     // its done stages' run time
};

// One line per scene (and the dataset stage when the batch has it).
std::vector<UnitStatus> batchStatus(const BatchPlan& plan);

// Scenes with a stage of the plan not done, in manifest order.
std::vector<int> scenesToRun(const BatchPlan& plan);

}  // namespace vklabel::batch
