#pragma once
// The fuse job (`vklabel fuse`, and any caller that needs a scene from a log): an RGB-D log
// fused over a range of frames into a scene folder:
//   trajectory.txt  TUM (timestamp tx ty tz qx qy qz qw), T_world_camera per processed frame,
//                   world = the first camera, as corrected by every loop closure; lost frames
//                   keep the last pose (and are marked lost in fusion_log.csv)
//   map.ply         the surfels (writeSurfelPly)
//   fusion_log.csv  per frame: status, ICP quality, surfels, stage wall times, loop events
//   scene.yaml      created, or updated with the log, the trajectory and the library (if given)
// Progress and stopping go through a FuseObserver.
#include <cstddef>
#include <functional>
#include <string>

#include "core/fusion/fusion_config.h"
#include "core/fusion/fusion_engine.h"
#include "core/gpu/context.h"
#include "core/io/frame_source.h"
#include "core/types/frame.h"
#include "core/types/intrinsics.h"

namespace vklabel::fusion {

struct FuseJobOptions {
  std::string log;  // any format io::openLog reads
  io::LogOptions log_options;
  std::string scene;   // the scene folder, created if missing
  std::string library; // object_data.yaml to record in scene.yaml; empty keeps the scene's
  int start = 0;       // the first frame
  int frames = -1;     // how many; -1: to the end of the log. `vklabel render` renders the range fused.
  int downsample = 1;  // fuse at 1/N resolution (io::downsampleFrame)
  FusionConfig config;
};

struct FuseResult {
  Intrinsics K;              // as fused, after downsampling
  size_t frames = 0;         // processed (the trajectory's poses): log frames start..start + frames - 1
  size_t log_frames = 0;     // in the log
  int lost = 0, loops = 0;   // lost frames, loop-closure events
  size_t surfels = 0;        // in map.ply
  bool stopped = false;      // the observer asked to stop
};

class FuseObserver {
 public:
  virtual ~FuseObserver() = default;
  // The log is open: where its camera came from (cameraOrigin) and, when format defaults stand in
  // for a missing camera file, the warning to show (cameraWarning).
  virtual void logOpened(const io::FrameSource& log) { (void)log; }
  // The log is open (log_frames frames), the engine set up for K, the scene folder exists.
  virtual void started(size_t log_frames, const Intrinsics& K) {
    (void)log_frames;
    (void)K;
  }
  // After each frame, the done-th of total; false stops the job, which then writes what was
  // fused so far.
  virtual bool frameDone(const FrameResult& result, int done, int total) = 0;
};

// Runs the job; observer may be null. Throws vklabel::Error on bad input (an unreadable log, a
// start past its end, an empty range) and when no frame was processed.
FuseResult fuseLog(const gpu::Context& ctx, const FuseJobOptions& options, FuseObserver* observer = nullptr);

// The log's intrinsics as fused at 1/downsample resolution.
Intrinsics fusedIntrinsics(const io::FrameSource& log, int downsample);
// What the job's frame reader applies to each frame for `downsample` (empty for 1).
std::function<Frame(Frame)> downsampler(int downsample);

}  // namespace vklabel::fusion
