#pragma once
// `vklabel render`: labels every frame of a scene folder (docs/scene.md) with the label
// rasteriser and writes the chosen dataset formats (docs/export.md).
//
// Everything is read and checked before the first file is written: the scene, its log and
// camera, the trajectory (one pose per log frame, matched by timestamp), the objects, the object
// library, every mesh, and each format's limits. Bad input throws vklabel::Error naming the item.
// Frames are written atomically and a frame whose files all exist is skipped, so re-running
// after a kill writes exactly the missing frames; per-scene files are rebuilt from per-frame
// records, so a resumed export is byte-identical to an uninterrupted one.
#include <functional>
#include <string>
#include <vector>

#include "core/export/exporter.h"
#include "core/gpu/context.h"

namespace vklabel::exporters {

struct RenderOptions {
  std::string scene;  // scene folder
  std::vector<Format> formats = allFormats();
  int first_frame = 0;  // frames [first_frame, end_frame) of the log, 0-based
  int end_frame = -1;   // -1 = to the end of the log
  double visibility_delta_m = 0.015;  // BOP's delta (bop_toolkit calc_gt_info: 15 mm)
  unsigned jobs = 0;    // PNG encode threads, 0 = one per hardware thread
  std::string out_dir;  // empty = SCENE/labels
  uint32_t batch = 8;   // frames per GPU submission (LabelRendererConfig::batch)
};

// "A:B" (frames A..B-1), "A:" (A to the end), ":B", or "A" (one frame). Throws on anything else.
void parseFrameRange(const std::string& text, int* first_frame, int* end_frame);

struct RenderProgress {
  int done = 0;  // frames handed to the writers so far in this run
  int todo = 0;  // frames this run renders (the range less the complete ones)
  double elapsed_s = 0.0;  // since the first frame started (loading and checks excluded)
};

struct RenderObserver {
  std::function<void(const std::string&)> warning;  // e.g. a mesh that does not look like metres
  // After every check passed, before the first frame (done = 0; todo = frames to render).
  std::function<void(const RenderProgress&)> start;
  std::function<void(const RenderProgress&)> progress;  // after each batch of frames
};

struct RenderSummary {
  std::string out_dir;
  std::string device;
  int frames_in_range = 0;
  int rendered = 0;  // written by this run
  int skipped = 0;   // complete from an earlier run
  double seconds = 0.0;  // the whole call, loading included
  double gpu_ms = 0.0;  // summed GPU time of the label rasteriser (0 if no timestamps)
};

RenderSummary renderScene(const gpu::Context& ctx, const RenderOptions& options, const RenderObserver& observer = {});

}  // namespace vklabel::exporters
