#include "core/batch/slurm.h"

#include <filesystem>
#include <sstream>

#include "core/batch/batch_job.h"
#include "core/batch/process.h"
#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::batch {

namespace fs = std::filesystem;

namespace {

std::string header(const SlurmOptions& o, const std::string& name, const std::string& output) {
  std::ostringstream s;
  s << "#!/bin/bash\n# Written by vklabel batch --slurm (docs/dataset.md); submit with sbatch.\n"
    << "#SBATCH --job-name=" << name << "\n#SBATCH --output=" << output << "\n#SBATCH --open-mode=append\n";
  if (!o.gres.empty()) s << "#SBATCH --gres=" << o.gres << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.time.empty()) s << "#SBATCH --time=" << o.time << "\n";
  for (const std::string& e : o.extra) s << "#SBATCH " << e << "\n";
  return s.str();
}

std::string command(const std::vector<std::string>& argv) {
  std::string s = "exec";
  for (const std::string& a : argv) {
    s += ' ';
    s += a == "$SLURM_ARRAY_TASK_ID" ? "\"$SLURM_ARRAY_TASK_ID\"" : shellQuote(a);
  }
  return s + "\n";
}

void writeScript(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  io::writeFileAtomic(path, text.data(), text.size());
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
}

std::string submit(const SlurmOptions& o, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {o.sbatch, "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::string out;
  const int status = runCaptured(argv, &out);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  VKL_CHECK(status == 0 && !out.empty()) << "batch --slurm: '" << o.sbatch << " --parsable " << args.back()
                                         << "' failed with status " << status << (out.empty() ? "" : ": " + out)
                                         << " (is Slurm running? try sinfo)";
  return out.substr(0, out.find(';'));  // "jobid;cluster" on multi-cluster setups
}

}  // namespace

SlurmJobs writeSlurmScripts(const BatchPlan& plan, const SlurmOptions& o) {
  const BatchState st(plan.state_dir);
  st.saveStages(plan.stages);
  SlurmJobs jobs;
  jobs.scenes = scenesToRun(plan);
  const fs::path dir = fs::path(plan.state_dir) / "slurm";
  fs::create_directories(fs::path(plan.state_dir) / "logs");  // Slurm opens --output there, and cannot make folders
  if (!jobs.scenes.empty()) {
    std::string array;
    for (int i : jobs.scenes) {
      if (!array.empty()) array += ',';
      array += std::to_string(i);
    }
    std::string text = header(o, o.job_name + "-scenes", (fs::path(plan.state_dir) / "logs" / "scene-%a.log").string());
    text += "#SBATCH --array=" + array + "\n";
    auto argv = taskCommand(plan, 0, plan.device);
    argv.back() = "$SLURM_ARRAY_TASK_ID";  // --scene's value
    text += command(argv);
    jobs.array_script = (dir / "scenes.sbatch").string();
    writeScript(jobs.array_script, text);
  }
  for (const Stage* s : plan.stages)
    if (!s->per_scene) {
      SlurmOptions whole = o;
      bool renders = false;
      for (const Stage* r : plan.stages) renders |= r->name == "render";
      // After the batch's render stage the dataset stage only links files; without it, it renders.
      if (renders) whole.gres.clear();
      std::string text = header(whole, o.job_name + "-dataset", st.datasetLog());
      text += command(taskCommand(plan, -1, plan.device));
      jobs.dataset_script = (dir / "dataset.sbatch").string();
      writeScript(jobs.dataset_script, text);
      break;
    }
  return jobs;
}

void submitSlurm(const BatchPlan&, const SlurmOptions& o, SlurmJobs* jobs) {
  if (!jobs->array_script.empty()) jobs->array_job = submit(o, {jobs->array_script});
  if (!jobs->dataset_script.empty()) {
    std::vector<std::string> args;
    if (!jobs->array_job.empty()) args.push_back("--dependency=afterok:" + jobs->array_job);
    args.push_back(jobs->dataset_script);
    jobs->dataset_job = submit(o, args);
  }
}

}  // namespace vklabel::batch
