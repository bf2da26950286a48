#include "core/export/export_times.h"

#include <ctime>

namespace vklabel::exporters {

namespace {

thread_local StageTimer* current = nullptr;

int64_t threadCpuNs() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

}  // namespace

const char* ExportTimes::name(Stage s) {
  static constexpr const char* kNames[kStages] = {"decode log", "unpack labels", "colour PNG", "depth PNGs", "label PNGs",
                                                  "mask PNGs",  "COCO RLE",      "records",    "file writes"};
  return s < kStages ? kNames[s] : "?";
}

StageTimer::StageTimer(ExportTimes* times, ExportTimes::Stage stage)
    : times_(times ? times : current ? current->times_ : nullptr), stage_(stage), outer_(current) {
  if (!times_) return;
  start_ = threadCpuNs();
  if (outer_) outer_->charge();
  current = this;
}

StageTimer::~StageTimer() {
  if (!times_) return;
  charge();
  current = outer_;
  if (outer_) outer_->start_ = threadCpuNs();
}

void StageTimer::charge() {
  const int64_t now = threadCpuNs();
  times_->ns[stage_] += now - start_;
  start_ = now;
}

}  // namespace vklabel::exporters
