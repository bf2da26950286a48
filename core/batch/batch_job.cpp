#include "core/batch/batch_job.h"

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/batch/process.h"
#include "core/types/error.h"
#include "core/util/interrupt.h"

namespace vklabel::batch {

namespace fs = std::filesystem;

namespace {

StageInputs inputsFor(const BatchPlan& plan, const dataset::ManifestScene* scene) {
  StageInputs in{.manifest = &plan.manifest, .scene = scene, .dataset_out = plan.dataset_out};
  for (const Stage* s : plan.stages) in.render_in_batch |= s->name == "render";
  return in;
}

std::vector<std::string> stageCommand(const BatchPlan& plan, const Stage& s, const dataset::ManifestScene* scene) {
  std::vector<std::string> argv = {plan.vklabel};
  if (!plan.device.empty()) argv.insert(argv.end(), {"--device", plan.device});
  const auto args = s.arguments(inputsFor(plan, scene));
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

std::string joined(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) {
    if (!s.empty()) s += ' ';
    s += shellQuote(a);
  }
  return s;
}

// Runs `stages` of one unit in order; a stage that runs invalidates the later stages' markers
// (their inputs changed).
int runStages(const BatchPlan& plan, const std::string& unit, const dataset::ManifestScene* scene,
              const std::vector<const Stage*>& stages, const std::string& log) {
  const BatchState st(plan.state_dir);
  const char* shown = scene ? unit.c_str() : "dataset";
  for (size_t k = 0; k < stages.size(); ++k) {
    const Stage& s = *stages[k];
    if (st.done(unit, s.name)) {
      std::printf("vklabel batch: %s: %s done already\n", shown, s.name.c_str());
      continue;
    }
    const auto argv = stageCommand(plan, s, scene);
    std::printf("vklabel batch: %s: %s: %s\n", shown, s.name.c_str(), joined(argv).c_str());
    std::fflush(stdout);
    st.markRunning(unit, s.name, plan.device);
    for (size_t later = k; later < stages.size(); ++later) st.clearDone(unit, stages[later]->name);
    if (scene) {  // the dataset is made from this scene: it must be built again
      for (const Stage* whole : plan.stages)
        if (!whole->per_scene) st.clearDone(kDatasetUnit, whole->name);
    }
    int status = 0;
    const auto t0 = std::chrono::steady_clock::now();
    waitProcess(spawnProcess(argv, log, ProcessGroup::Inherit), &status);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.clearRunning(unit);
    if (status != 0) {
      st.markFailed(unit, s.name, status, plan.device);
      std::printf("vklabel batch: %s: %s failed with status %d\n", shown, s.name.c_str(), status);
      std::fflush(stdout);
      return status;
    }
    st.markDone(unit, s.name, plan.device, seconds);
  }
  std::fflush(stdout);
  return 0;
}

std::vector<const Stage*> stagesOf(const BatchPlan& plan, bool per_scene) {
  std::vector<const Stage*> out;
  for (const Stage* s : plan.stages)
    if (s->per_scene == per_scene) out.push_back(s);
  return out;
}

}  // namespace

BatchPlan makePlan(const BatchOptions& o) {
  BatchPlan plan;
  plan.manifest = dataset::loadManifest(o.manifest);
  plan.stages = parseStages(o.stages);
  plan.state_dir = o.state_dir.empty() ? defaultStateDir(plan.manifest.path) : fs::absolute(o.state_dir).string();
  plan.dataset_out = o.dataset_out.empty() ? plan.manifest.output : fs::absolute(o.dataset_out).lexically_normal().string();
  plan.vklabel = o.vklabel;
  plan.device = o.device;
  VKL_CHECK(fs::exists(plan.vklabel)) << "batch: the vklabel executable " << plan.vklabel << " is not there";
  for (const Stage* s : plan.stages) {
    if (s->name == "dataset") {
      VKL_CHECK(!plan.dataset_out.empty())
          << plan.manifest.path << ": the dataset stage needs a folder: give --out DIR or an 'output:' key";
    }
    for (const auto& scene : plan.manifest.scenes)  // every stage's inputs, before anything runs
      if (s->per_scene) stageCommand(plan, *s, &scene);
  }
  return plan;
}

int runSceneTask(const BatchPlan& plan, int index) {
  VKL_CHECK(index >= 0 && size_t(index) < plan.manifest.scenes.size())
      << "batch task: scene " << index << " is not in " << plan.manifest.path << " (it has "
      << plan.manifest.scenes.size() << " scenes, 0-based)";
  const dataset::ManifestScene& scene = plan.manifest.scenes[size_t(index)];
  return runStages(plan, scene.name, &scene, stagesOf(plan, true), "");
}

int runManifestStages(const BatchPlan& plan, const std::string& log) {
  return runStages(plan, kDatasetUnit, nullptr, stagesOf(plan, false), log);
}

std::vector<std::string> taskCommand(const BatchPlan& plan, int index, const std::string& device) {
  std::vector<std::string> argv = {plan.vklabel};
  if (!device.empty()) argv.insert(argv.end(), {"--device", device});
  argv.insert(argv.end(), {"batch", "task", plan.manifest.path, "--stages", stageList(plan.stages), "--state",
                           plan.state_dir});
  if (!plan.dataset_out.empty()) argv.insert(argv.end(), {"--out", plan.dataset_out});
  if (index >= 0) argv.insert(argv.end(), {"--scene", std::to_string(index)});
  else argv.push_back("--manifest-stages");
  return argv;
}

BatchResult runLocal(const BatchPlan& plan, int jobs, const std::vector<WorkerDevice>& devices,
                     const BatchObserver& observer) {
  const BatchState st(plan.state_dir);
  st.saveStages(plan.stages);
  const util::InterruptScope interrupt_scope;
  BatchResult r;
  const std::vector<int> todo = scenesToRun(plan);
  r.scenes_skipped = int(plan.manifest.scenes.size() - todo.size());
  std::vector<std::string> device_args;
  for (const WorkerDevice& d : devices) device_args.push_back(d.device_arg.empty() ? plan.device : d.device_arg);
  Scheduler scheduler(device_args, jobs, todo);
  struct Worker {
    Assignment a;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Worker> running;
  auto event = [&](const Assignment& a) {
    return WorkerEvent{
        .unit = {.name = plan.manifest.scenes[size_t(a.scene)].name, .index = a.scene, .log = st.sceneLog(a.scene)},
        .device = a.device,
        .attempt = a.attempt};
  };
  // `stopped`: the batch was interrupted, so the scene counts as failed and is not retried.
  auto finish = [&](const Worker& w, int status, bool stopped) {
    WorkerEvent e = event(w.a);
    e.status = status;
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - w.start).count();
    e.outcome = scheduler.finished(w.a.slot, status == 0 && !stopped, e.seconds);
    if (stopped) e.outcome = SceneOutcome::Failed;
    if (e.outcome == SceneOutcome::Failed) ++r.scenes_failed;
    if (e.outcome == SceneOutcome::Retry) ++r.scenes_retried;
    if (observer.finished) observer.finished(e);
  };
  while (!scheduler.done()) {
    while (auto a = scheduler.next()) {
      const pid_t pid = spawnProcess(taskCommand(plan, a->scene, a->device_arg), st.sceneLog(a->scene), ProcessGroup::Own);
      running[pid] = {*a, std::chrono::steady_clock::now()};
      if (a->attempt == 1) ++r.scenes_run;
      if (observer.started) observer.started(event(*a));
    }
    int status = 0;
    const pid_t pid = waitProcess(-1, &status, true);
    if (pid == 0) {  // interrupted: Ctrl-C reaches only our own group, so pass it on to each worker's
      r.interrupted_by = util::interruptSignal();
      for (const auto& [worker, w] : running) ::kill(-worker, SIGTERM);
      for (const auto& [worker, w] : running) {
        waitProcess(worker, &status);
        finish(w, status, true);
      }
      r.devices = scheduler.tallies();
      return r;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    finish(it->second, status, false);
    running.erase(it);
  }
  r.devices = scheduler.tallies();
  if (stagesOf(plan, false).empty() || !scenesToRun(plan).empty()) return r;
  const WorkerEvent whole{.unit = {.name = "dataset", .log = st.datasetLog()}};
  if (observer.started) observer.started(whole);
  r.manifest_stages_run = true;
  const auto t0 = std::chrono::steady_clock::now();
  r.manifest_stages_status = runManifestStages(plan, st.datasetLog());
  WorkerEvent end = whole;
  end.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  end.status = r.manifest_stages_status;
  end.outcome = end.status == 0 ? SceneOutcome::Done : SceneOutcome::Failed;
  if (observer.finished) observer.finished(end);
  return r;
}

}  // namespace vklabel::batch
