#include "core/batch/batch_state.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/batch/process.h"
#include "core/io/files.h"

namespace vklabel::batch {

namespace fs = std::filesystem;

namespace {

void writeText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  io::writeFileAtomic(path, text.data(), text.size());
}

std::string onDevice(const std::string& device) { return device.empty() ? "" : " on device " + device; }

// The words after `key` in a marker line ("done on device 1 in 2.5 s": "device" -> "1").
std::string wordAfter(const std::string& line, const std::string& key) {
  std::istringstream in(line);
  for (std::string word; in >> word;)
    if (word == key && in >> word) return word;
  return "";
}

std::string readLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

std::string defaultStateDir(const std::string& manifest) {
  fs::path p = fs::absolute(manifest).lexically_normal();
  p.replace_extension(".batch");
  return p.string();
}

std::string BatchState::sceneLog(int index) const {
  return (fs::path(dir_) / "logs" / ("scene-" + std::to_string(index) + ".log")).string();
}
std::string BatchState::datasetLog() const { return (fs::path(dir_) / "logs" / "dataset.log").string(); }
std::string BatchState::marker(const std::string& unit, const std::string& name) const {
  return (fs::path(dir_) / "markers" / unit / name).string();
}
bool BatchState::done(const std::string& unit, const std::string& stage) const {
  return fs::exists(marker(unit, stage + ".done"));
}
void BatchState::markRunning(const std::string& unit, const std::string& stage, const std::string& device) const {
  writeText(marker(unit, "running"), hostName() + " " + std::to_string(::getpid()) + " " + stage +
                                         (device.empty() ? "" : " " + device) + "\n");
}
void BatchState::markDone(const std::string& unit, const std::string& stage, const std::string& device,
                          double seconds) const {
  fs::remove(marker(unit, stage + ".failed"));
  char took[32];
  std::snprintf(took, sizeof(took), " in %.1f s", seconds);
  writeText(marker(unit, stage + ".done"), "done" + onDevice(device) + took + "\n");
}
void BatchState::markFailed(const std::string& unit, const std::string& stage, int status,
                            const std::string& device) const {
  writeText(marker(unit, stage + ".failed"), "status " + std::to_string(status) + onDevice(device) + "\n");
}
void BatchState::clearRunning(const std::string& unit) const { fs::remove(marker(unit, "running")); }
void BatchState::clearDone(const std::string& unit, const std::string& stage) const {
  fs::remove(marker(unit, stage + ".done"));
}
void BatchState::saveStages(const std::vector<const Stage*>& stages) const {
  writeText((fs::path(dir_) / "stages").string(), stageList(stages) + "\n");
}
std::string BatchState::savedStages() const { return readLine((fs::path(dir_) / "stages").string()); }

const char* unitStateName(UnitState s) {
  switch (s) {
    case UnitState::Pending: return "pending";
    case UnitState::Running: return "running";
    case UnitState::Done: return "done";
    case UnitState::Failed: return "failed";
  }
  return "?";
}

namespace {

UnitStatus unitStatus(const BatchState& st, const std::string& unit, const std::vector<const Stage*>& stages) {
  UnitStatus u{.name = unit == kDatasetUnit ? "dataset" : unit};
  const fs::path markers = fs::path(st.dir()) / "markers" / unit;
  std::string done;
  bool all_done = true;
  for (const Stage* s : stages) {
    if (st.done(unit, s->name)) {
      if (!done.empty()) done += ',';
      done += s->name;
      const std::string line = readLine((markers / (s->name + ".done")).string());
      if (const std::string device = wordAfter(line, "device"); !device.empty()) u.device = device;
      const std::string seconds = wordAfter(line, "in");
      u.seconds += seconds.empty() ? 0 : std::strtod(seconds.c_str(), nullptr);
      continue;
    }
    all_done = false;
    if (fs::exists(markers / (s->name + ".failed"))) {
      u.state = UnitState::Failed;
      const std::string line = readLine((markers / (s->name + ".failed")).string());
      u.detail = s->name + " failed with " + line;
      if (const std::string device = wordAfter(line, "device"); !device.empty()) u.device = device;
      break;
    }
  }
  if (fs::exists(markers / "running")) {
    std::istringstream in(readLine((markers / "running").string()));
    std::string host, stage, device;
    pid_t pid = 0;
    in >> host >> pid >> stage >> device;
    if (!device.empty()) u.device = device;
    if (host != hostName() || processAlive(pid)) {
      u.state = UnitState::Running;
      u.detail = stage + " running on " + host + " (pid " + std::to_string(pid) +
                 (device.empty() ? "" : ", device " + device) + ")";
    } else {
      u.state = UnitState::Failed;
      u.detail = stage + " was killed (pid " + std::to_string(pid) + " is gone); re-run the batch to redo it";
    }
  } else if (all_done) {
    u.state = UnitState::Done;
    u.detail = done;
  } else if (u.state == UnitState::Pending && !done.empty()) {
    u.detail = "done: " + done;
  }
  return u;
}

}  // namespace

std::vector<UnitStatus> batchStatus(const BatchPlan& plan) {
  const BatchState st(plan.state_dir);
  std::vector<const Stage*> scene_stages, whole;
  for (const Stage* s : plan.stages) (s->per_scene ? scene_stages : whole).push_back(s);
  std::vector<UnitStatus> out;
  for (size_t i = 0; i < plan.manifest.scenes.size(); ++i) {
    UnitStatus u = unitStatus(st, plan.manifest.scenes[i].name, scene_stages);
    u.index = int(i);
    u.log = st.sceneLog(int(i));
    out.push_back(u);
  }
  if (!whole.empty()) {
    UnitStatus u = unitStatus(st, kDatasetUnit, whole);
    u.log = st.datasetLog();
    out.push_back(u);
  }
  return out;
}

std::vector<int> scenesToRun(const BatchPlan& plan) {
  const BatchState st(plan.state_dir);
  std::vector<int> todo;
  for (size_t i = 0; i < plan.manifest.scenes.size(); ++i)
    for (const Stage* s : plan.stages)
      if (s->per_scene && !st.done(plan.manifest.scenes[i].name, s->name)) {
        todo.push_back(int(i));
        break;
      }
  return todo;
}

}  // namespace vklabel::batch
