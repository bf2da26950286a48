// vklabel batch: a manifest's scenes through fuse / render / dataset, locally in parallel or as a
// Slurm job array (core/batch, docs/dataset.md).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/batch/batch_job.h"
#include "core/batch/slurm.h"
#include "core/gpu/context.h"
#include "core/types/error.h"
#include "core/util/interrupt.h"
#include "tools/vklabel/commands.h"

namespace vklabel::cli {

namespace {

struct BatchCommandOptions {
  batch::BatchOptions batch;
  int jobs = 2;
  std::string devices;
  bool slurm = false, dry_run = false;
  batch::SlurmOptions slurm_options;
  int scene = -1;  // batch task
  bool manifest_stages = false;
};

std::string selfPath() { return std::filesystem::read_symlink("/proc/self/exe").string(); }

void addPlanOptions(CLI::App* sub, BatchCommandOptions& o) {
  sub->add_option("--stages", o.batch.stages,
                  "Comma-separated stages, run in this order per scene: fuse, mesh, render, then dataset once over "
                  "all scenes");
  sub->add_option("--state", o.batch.state_dir, "Folder of logs and completion markers (default: MANIFEST.batch)");
  sub->add_option("-o,--out", o.batch.dataset_out, "Dataset folder of the dataset stage (default: the manifest's output)");
}

batch::BatchPlan plan(BatchCommandOptions& o, const GlobalOptions& global) {
  o.batch.vklabel = selfPath();
  o.batch.device = global.device;
  return batch::makePlan(o.batch);
}

void printStatus(const batch::BatchPlan& p) {
  int counts[4] = {};
  struct PerDevice {
    int counts[4] = {};
    double seconds = 0;
  };
  std::map<std::string, PerDevice> devices;  // scenes by the device of their last stage (local runs)
  for (const batch::UnitStatus& u : batch::batchStatus(p)) {
    ++counts[int(u.state)];
    if (u.index >= 0 && !u.device.empty()) {
      ++devices[u.device].counts[int(u.state)];
      devices[u.device].seconds += u.seconds;
    }
    std::printf("%-4s %-24s %-8s %s  (log %s)\n", u.index >= 0 ? std::to_string(u.index).c_str() : "-", u.name.c_str(),
                batch::unitStateName(u.state), u.detail.c_str(), u.log.c_str());
  }
  std::printf("%d done, %d failed, %d running, %d pending\n", counts[int(batch::UnitState::Done)],
              counts[int(batch::UnitState::Failed)], counts[int(batch::UnitState::Running)],
              counts[int(batch::UnitState::Pending)]);
  for (const auto& [device, d] : devices)
    std::printf("device %s: %d done, %d failed, %d running; %.1f s in done stages\n", device.c_str(),
                d.counts[int(batch::UnitState::Done)], d.counts[int(batch::UnitState::Failed)],
                d.counts[int(batch::UnitState::Running)], d.seconds);
}


// The devices of a local run: --devices, else --device / $VKLABEL_DEVICE, else every discrete GPU.
batch::DeviceSelection workerDevices(const BatchCommandOptions& o, const GlobalOptions& global) {
  std::vector<batch::AvailableDevice> available;
  for (const gpu::DeviceInfo& d : gpu::listDevices()) {
    const batch::DeviceKind kind = d.type == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU     ? batch::DeviceKind::Discrete
                                   : d.type == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU ? batch::DeviceKind::Integrated
                                   : d.type == VK_PHYSICAL_DEVICE_TYPE_CPU            ? batch::DeviceKind::Cpu
                                                                                      : batch::DeviceKind::Other;
    available.push_back({.index = d.index, .name = d.name, .kind = kind});
  }
  std::string single = global.device;
  if (const char* env = std::getenv("VKLABEL_DEVICE"); single.empty() && env) single = env;
  return batch::selectDevices(available, o.devices, single);
}

// Per device: scenes done / failed / running and its workers' time, as the run ends.
void printDeviceSummary(const std::vector<batch::WorkerDevice>& devices, const std::vector<batch::DeviceTally>& tallies) {
  std::printf("%-40s %6s %6s %8s %10s\n", "device", "done", "failed", "running", "busy s");
  for (size_t k = 0; k < devices.size(); ++k) {
    const batch::DeviceTally& t = tallies[k];
    std::printf("%-40s %6d %6d %8d %10.1f%s\n", devices[k].label.c_str(), t.done, t.failed, t.running, t.busy_seconds,
                t.retired ? "  (retired: its scenes failed in a row)" : "");
  }
}

}  // namespace

void registerBatch(CLI::App& app, const GlobalOptions& global) {
  auto o = std::make_shared<BatchCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "batch",
      "Run the stages of every scene of a manifest (docs/dataset.md): locally, --jobs worker processes on each of "
      "--devices (default: every discrete GPU; the CPU device only when there is no GPU), scenes handed out as "
      "workers free up; or with --slurm as an sbatch job array (one task per scene). Each stage of each scene "
      "leaves a completion marker, so re-running the batch redoes only what is missing.");
  sub->add_option("manifest", o->batch.manifest, "Manifest file (scenes with path, split, name, log)");
  addPlanOptions(sub, *o);
  sub->add_option("--jobs", o->jobs, "Local mode: worker processes per device (scenes at once = jobs x devices)")
      ->check(CLI::Range(1, 256));
  sub->add_option("--devices", o->devices,
                  "Local mode: Vulkan devices, comma-separated indices or names as 'vklabel devices' lists them "
                  "(a name takes every device it matches; one named twice runs twice the workers). Default: --device "
                  "or $VKLABEL_DEVICE when given, else every discrete GPU, else every integrated GPU, else the CPU "
                  "device (lavapipe)");
  sub->add_flag("--slurm", o->slurm, "Submit an sbatch job array instead of running locally");
  sub->add_flag("--dry-run", o->dry_run, "With --slurm: write the sbatch scripts under STATE/slurm, submit nothing");
  sub->add_option("--gres", o->slurm_options.gres, "With --slurm: generic resources per task ('' for none)");
  sub->add_option("--partition", o->slurm_options.partition, "With --slurm: partition (default: the cluster's)");
  sub->add_option("--time", o->slurm_options.time, "With --slurm: time limit per task, e.g. 02:00:00 (default: the partition's)");
  sub->add_option("--sbatch-arg", o->slurm_options.extra, "With --slurm: another #SBATCH line, e.g. --mem=16G (repeatable)");
  sub->add_option("--sbatch", o->slurm_options.sbatch, "With --slurm: the submit command");
  sub->require_subcommand(0, 1);

  CLI::App* status = sub->add_subcommand("status", "One line per scene: done / failed / running / pending, with its log");
  status->add_option("manifest", o->batch.manifest, "Manifest file")->required();
  status->add_option("--state", o->batch.state_dir, "Folder of logs and markers (default: MANIFEST.batch)");
  status->add_option("--stages", o->batch.stages, "Stages to report (default: those of the last batch run)");
  status->callback([&global, o] {
    if (o->batch.stages == batch::BatchOptions{}.stages) {
      const std::string saved = batch::BatchState(o->batch.state_dir.empty() ? batch::defaultStateDir(o->batch.manifest)
                                                                               : o->batch.state_dir)
                                    .savedStages();
      if (!saved.empty()) o->batch.stages = saved;
    }
    printStatus(plan(*o, global));
  });

  CLI::App* task = sub->add_subcommand("task", "Run one scene's stages (what each local worker and Slurm array task runs)");
  task->add_option("manifest", o->batch.manifest, "Manifest file")->required();
  addPlanOptions(task, *o);
  task->add_option("--scene", o->scene, "Manifest index of the scene (0-based)");
  task->add_flag("--manifest-stages", o->manifest_stages, "Run the stages over the whole manifest (dataset) instead");
  task->callback([&global, o] {
    const batch::BatchPlan p = plan(*o, global);
    VKL_CHECK((o->scene >= 0) != o->manifest_stages) << "batch task: give --scene I or --manifest-stages";
    const int status = o->manifest_stages ? batch::runManifestStages(p, "") : batch::runSceneTask(p, o->scene);
    VKL_CHECK(status == 0) << "batch task: a stage failed with status " << status;
  });

  sub->callback([sub, &global, o] {
    if (!sub->get_subcommands().empty()) return;
    VKL_CHECK(!o->batch.manifest.empty()) << "batch: give a MANIFEST (vklabel batch --help)";
    VKL_CHECK(o->slurm || !o->dry_run) << "batch: --dry-run only goes with --slurm";
    VKL_CHECK(!o->slurm || o->devices.empty())
        << "batch: --devices is for local mode (with --slurm each task gets its GPU from --gres)";
    const batch::BatchPlan p = plan(*o, global);
    if (o->slurm) {
      batch::SlurmJobs jobs = batch::writeSlurmScripts(p, o->slurm_options);
      if (jobs.array_script.empty() && jobs.dataset_script.empty()) {
        std::printf("every stage of every scene is done already\n");
        return;
      }
      if (!o->dry_run) batch::submitSlurm(p, o->slurm_options, &jobs);
      if (!jobs.array_script.empty())
        std::printf("%s %s: %zu scenes%s%s\n", o->dry_run ? "wrote" : "submitted", jobs.array_script.c_str(),
                    jobs.scenes.size(), jobs.array_job.empty() ? "" : ", job ", jobs.array_job.c_str());
      if (!jobs.dataset_script.empty())
        std::printf("%s %s%s%s\n", o->dry_run ? "wrote" : "submitted", jobs.dataset_script.c_str(),
                    jobs.dataset_job.empty() ? "" : ", job ", jobs.dataset_job.c_str());
      std::printf("progress: vklabel batch status %s%s\n", p.manifest.path.c_str(),
                  o->batch.state_dir.empty() ? "" : (" --state " + p.state_dir).c_str());
      return;
    }
    const batch::DeviceSelection sel = workerDevices(*o, global);
    std::fprintf(stderr, "vklabel batch: %d worker%s on each of %zu device%s (%s):", o->jobs, o->jobs == 1 ? "" : "s",
                 sel.devices.size(), sel.devices.size() == 1 ? "" : "s", sel.note.c_str());
    for (const auto& d : sel.devices) std::fprintf(stderr, " [%s]", d.label.c_str());
    std::fprintf(stderr, "\n");
    // " on DEVICE", or nothing for the dataset stage (run by this process).
    auto on = [&sel](const batch::WorkerEvent& e) {
      return e.device < 0 ? std::string() : " on " + sel.devices[size_t(e.device)].label;
    };
    batch::BatchObserver observer;
    observer.started = [&](const batch::WorkerEvent& e) {
      std::fprintf(stderr, "vklabel batch: %s started%s%s (log %s)\n", e.unit.name.c_str(), on(e).c_str(),
                   e.attempt > 1 ? ", second try" : "", e.unit.log.c_str());
    };
    observer.finished = [&](const batch::WorkerEvent& e) {
      if (e.outcome == batch::SceneOutcome::Done)
        std::fprintf(stderr, "vklabel batch: %s done%s in %.1f s\n", e.unit.name.c_str(), on(e).c_str(), e.seconds);
      else
        std::fprintf(stderr, "vklabel batch: %s failed%s with status %d after %.1f s, see %s%s\n", e.unit.name.c_str(),
                     on(e).c_str(), e.status, e.seconds, e.unit.log.c_str(),
                     e.outcome == batch::SceneOutcome::Retry ? "; trying another device" : "");
    };
    const auto r = batch::runLocal(p, o->jobs, sel.devices, observer);
    printDeviceSummary(sel.devices, r.devices);
    VKL_CHECK(r.interrupted_by == 0) << "batch: interrupted (" << util::signalName(r.interrupted_by) << "): "
                                     << r.scenes_failed << " running scenes stopped; run the same command again to "
                                        "redo what they did not finish";
    const std::string retried =
        r.scenes_retried > 0 ? ", " + std::to_string(r.scenes_retried) + " retried on another device" : "";
    std::printf("%d scenes run (%d failed%s), %d done already%s\n", r.scenes_run, r.scenes_failed, retried.c_str(),
                r.scenes_skipped,
                r.manifest_stages_run ? (r.manifest_stages_status == 0 ? "; dataset built" : "; dataset stage failed")
                                      : "");
    VKL_CHECK(r.scenes_failed == 0 && r.manifest_stages_status == 0)
        << "batch: some stages failed (vklabel batch status " << p.manifest.path << ")";
  });
}

}  // namespace vklabel::cli
