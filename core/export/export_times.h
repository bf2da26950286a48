#pragma once
// Where the export's CPU time goes, by stage: thread CPU time (so waiting for a core or for the
// disk is not counted), summed over the threads that did the work. Set ExportScene::times (and
// the label job's, LabelJobOptions::times) to collect it; `vklabel render --times` and
// `vklabel bench render` print it.
#include <array>
#include <atomic>
#include <cstdint>

namespace vklabel::exporters {

struct ExportTimes {
  enum Stage {
    kDecode,    // reading the log's frame (colour and depth decode)
    kUnpack,    // labels out of the renderer's readback memory, masks copied
    kColorPng,  // the colour image's PNG (once per frame, shared by the formats)
    kDepthPng,  // sensor depth to integer units and its PNGs (LabelFusion mm, BOP 0.1 mm)
    kLabelPng,  // LabelFusion's _labels.png and _color_labels.png
    kMaskPng,   // BOP's mask and mask_visib PNGs
    kCoco,      // COCO boxes and RLE
    kRecords,   // per-frame text: JSON records, _poses.yaml, _utime.txt
    kWrites,    // file writes (temporary file, rename)
    kStages
  };
  static const char* name(Stage s);
  std::array<std::atomic<int64_t>, kStages> ns{};
};

// Charges the thread CPU time of its scope to `stage`. A timer inside another pauses the outer
// one, so each nanosecond is charged once (e.g. the write inside a PNG stage goes to kWrites).
// With times == null it charges to the enclosing timer's ExportTimes, or nothing.
class StageTimer {
 public:
  StageTimer(ExportTimes* times, ExportTimes::Stage stage);
  ~StageTimer();
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  void charge();
  ExportTimes* times_;
  ExportTimes::Stage stage_;
  int64_t start_ = 0;
  StageTimer* outer_;
};

}  // namespace vklabel::exporters
