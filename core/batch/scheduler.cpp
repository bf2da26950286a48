#include "core/batch/scheduler.h"

#include <algorithm>

#include "core/types/error.h"

namespace vklabel::batch {

Scheduler::Scheduler(std::vector<std::string> devices, int slots_per_device, std::vector<int> scenes)
    : devices_(std::move(devices)), slots_per_device_(slots_per_device), waiting_(std::move(scenes)) {
  VKL_CHECK(!devices_.empty()) << "batch: no device to run on";
  VKL_CHECK(slots_per_device_ >= 1) << "--jobs must be at least 1";
  std::reverse(waiting_.begin(), waiting_.end());
  busy_.assign(devices_.size() * size_t(slots_per_device_), false);
}

std::optional<Assignment> Scheduler::next() {
  if (waiting_.empty()) return std::nullopt;
  const size_t n = devices_.size();
  int best = -1, best_load = 0;
  for (size_t d = 0; d < n; ++d) {
    int load = 0, free_slot = -1;
    for (size_t s = d; s < busy_.size(); s += n) {
      if (busy_[s]) ++load;
      else if (free_slot < 0) free_slot = int(s);
    }
    if (free_slot >= 0 && (best < 0 || load < best_load)) best = free_slot, best_load = load;
  }
  if (best < 0) return std::nullopt;
  busy_[size_t(best)] = true;
  const Assignment a{waiting_.back(), best, devices_[size_t(best) % n]};
  waiting_.pop_back();
  return a;
}

void Scheduler::finished(int slot) {
  VKL_CHECK(slot >= 0 && size_t(slot) < busy_.size() && busy_[size_t(slot)]) << "batch: slot " << slot << " is not busy";
  busy_[size_t(slot)] = false;
}

bool Scheduler::done() const { return waiting_.empty() && busy() == 0; }

int Scheduler::busy() const { return int(std::count(busy_.begin(), busy_.end(), true)); }

}  // namespace vklabel::batch
