#pragma once
// Slurm mode of the batch job: an sbatch job array with one task per scene that still has a
// stage to do (each task runs `vklabel batch task ... --scene $SLURM_ARRAY_TASK_ID`), and, when the
// batch has the dataset stage, a second job that depends on the array (afterok).
#include <string>
#include <vector>

#include "core/batch/batch_state.h"

namespace vklabel::batch {

struct SlurmOptions {
  std::string gres = "gpu:1";  // --gres per task; empty: none
  std::string partition;       // empty: the cluster's default
  std::string time;            // --time per task, e.g. 02:00:00; empty: the partition's default
  std::string job_name = "vklabel";
  std::vector<std::string> extra;  // more #SBATCH lines, e.g. "--mem=16G"
  std::string sbatch = "sbatch";   // the submit command
};

struct SlurmJobs {
  std::vector<int> scenes;       // the array's task ids (manifest indices)
  std::string array_script;      // STATE/slurm/scenes.sbatch; empty when no scene has work
  std::string dataset_script;    // STATE/slurm/dataset.sbatch; empty without the dataset stage
  std::string array_job, dataset_job;  // job ids once submitted
};

// Writes the scripts (nothing is submitted): `--array` lists the scenes with a stage not done.
SlurmJobs writeSlurmScripts(const BatchPlan& plan, const SlurmOptions& options);
// Submits the scripts with `sbatch --parsable`, the dataset job after the array (afterok).
// Throws vklabel::Error with sbatch's output when it fails.
void submitSlurm(const BatchPlan& plan, const SlurmOptions& options, SlurmJobs* jobs);

}  // namespace vklabel::batch
