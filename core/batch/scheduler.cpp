#include "core/batch/scheduler.h"

#include <algorithm>

#include "core/types/error.h"

namespace vklabel::batch {

Scheduler::Scheduler(std::vector<std::string> devices, int slots_per_device, std::vector<int> scenes)
    : devices_(std::move(devices)), slots_per_device_(slots_per_device) {
  VKL_CHECK(!devices_.empty()) << "batch: no device to run on";
  VKL_CHECK(slots_per_device_ >= 1) << "--jobs must be at least 1";
  for (int s : scenes) waiting_.push_back({.scene = s});
  slots_.resize(devices_.size() * size_t(slots_per_device_));
  tallies_.resize(devices_.size());
}

bool Scheduler::mayRun(const Waiting& w, int device) const {
  return !tallies_[size_t(device)].retired && std::find(w.tried.begin(), w.tried.end(), device) == w.tried.end();
}

bool Scheduler::anyDeviceFor(const Waiting& w) const {
  for (int d = 0; d < deviceCount(); ++d)
    if (mayRun(w, d)) return true;
  return false;
}

std::optional<Assignment> Scheduler::next() {
  const size_t n = devices_.size();
  // Devices with a free slot, least busy first (stable: the first device on ties).
  std::vector<int> order;
  for (size_t d = 0; d < n; ++d)
    if (!tallies_[d].retired && tallies_[d].running < slots_per_device_) order.push_back(int(d));
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return tallies_[size_t(a)].running < tallies_[size_t(b)].running; });
  for (int d : order) {
    const auto w = std::find_if(waiting_.begin(), waiting_.end(), [&](const Waiting& x) { return mayRun(x, d); });
    if (w == waiting_.end()) continue;
    size_t slot = size_t(d);
    while (slots_[slot].busy) slot += n;
    slots_[slot] = {.scene = *w, .busy = true};
    waiting_.erase(w);
    ++tallies_[size_t(d)].running;
    const Waiting& got = slots_[slot].scene;
    return Assignment{.scene = got.scene,
                      .slot = int(slot),
                      .device = d,
                      .device_arg = devices_[size_t(d)],
                      .attempt = int(got.tried.size()) + 1};
  }
  return std::nullopt;
}

void Scheduler::retire(int device) {
  tallies_[size_t(device)].retired = true;
  // Scenes that only this device could still have taken fail now instead of waiting forever.
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    if (anyDeviceFor(*it)) {
      ++it;
      continue;
    }
    failed_.push_back(it->scene);
    it = waiting_.erase(it);
  }
}

SceneOutcome Scheduler::finished(int slot, bool ok, double seconds) {
  VKL_CHECK(slot >= 0 && size_t(slot) < slots_.size() && slots_[size_t(slot)].busy)
      << "batch: slot " << slot << " is not busy";
  Running& r = slots_[size_t(slot)];
  r.busy = false;
  const int d = slot % deviceCount();
  DeviceTally& t = tallies_[size_t(d)];
  --t.running;
  t.busy_seconds += seconds;
  if (ok) {
    ++t.done;
    t.failure_streak = 0;
    return SceneOutcome::Done;
  }
  ++t.failed;
  ++t.failure_streak;
  Waiting w = std::move(r.scene);
  w.tried.push_back(d);
  const int active = int(std::count_if(tallies_.begin(), tallies_.end(), [](const DeviceTally& x) { return !x.retired; }));
  if (t.failure_streak >= kFailuresToRetire && active > 1) retire(d);
  if (int(w.tried.size()) < kMaxAttempts && anyDeviceFor(w)) {
    waiting_.insert(waiting_.begin(), std::move(w));
    return SceneOutcome::Retry;
  }
  failed_.push_back(w.scene);
  return SceneOutcome::Failed;
}

bool Scheduler::done() const { return waiting_.empty() && busy() == 0; }

int Scheduler::busy() const {
  return int(std::count_if(slots_.begin(), slots_.end(), [](const Running& r) { return r.busy; }));
}

}  // namespace vklabel::batch
