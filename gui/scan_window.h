#pragma once
// The window of `vklabel scan`: the fuse job (fusion::fuseStream) runs on its own thread with its
// own GPU context, and the window observes it: the map as it grows (splats, from a snapshot taken
// a few times a second; the view follows the camera or orbits freely), the current colour and
// depth, tracking state, loop events, fusion fps, latency, skipped and dropped frames.
// Keys: Space pause, R reset, S save, F follow/orbit, Escape stop (the scene is written).
// A replay (gui/replay.h) drives it headless: `key NAME`, `wait N` (view frames), `frame N`
// (let fusion run until log frame N is fused, then hold it there, so a screenshot shows exactly
// that state), `drag`, `scroll`, `screenshot NAME`, `quit`. Replays show no timings, so their
// screenshots are reproducible.
#include <optional>
#include <string>

#include "core/capture/frame_stream.h"
#include "core/fusion/fuse_job.h"
#include "core/gpu/context.h"
#include "gui/presenter.h"
#include "gui/replay.h"

namespace vklabel::gui {

struct ScanWindowOptions {
  int width = 1280, height = 800;
  const ReplayScript* replay = nullptr;
  std::string screenshot_dir;
  double map_refresh_s = 0.25;  // how often the job snapshots the map for the view
  bool close_at_end = false;    // close when the stream ends (benchmarks, scripts); else on Escape
  PresentMode present = PresentMode::automatic;
};

struct ScanWindowResult {
  int status = 0;                         // non-zero: a replay event failed or validation spoke
  std::optional<fusion::FuseResult> fused;  // unset when the job failed (its error was printed)
  std::string stats_json;                 // fusion::ScanStats::json with the view's fps
};

ScanWindowResult runScanWindow(gpu::ContextOptions options, capture::FrameStream& stream,
                               const fusion::StreamJobOptions& job, capture::FrameSink* recorder,
                               const ScanWindowOptions& window);

}  // namespace vklabel::gui
