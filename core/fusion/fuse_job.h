#pragma once
// The fuse job (`vklabel fuse`, `vklabel scan`, and any caller that needs a scene from frames):
// a log read frame by frame, or a live FrameStream, fused into a scene folder by one per-frame
// loop:
//   trajectory.txt  TUM (timestamp tx ty tz qx qy qz qw), T_world_camera per frame from the first
//                   fused one to the last, world = the first camera, as corrected by every loop
//                   closure; lost frames keep the last pose (marked lost in fusion_log.csv);
//                   frames a stream skipped because fusion fell behind (or was paused) get the
//                   pose interpolated between the fused frames around them (marked skipped), so
//                   `vklabel render` renders every frame of the range
//   map.ply         the surfels (writeSurfelPly)
//   fusion_log.csv  per frame: status, ICP quality, surfels, stage wall times, loop events, and
//                   with refine_poses the refinement's outcome (refined, or kept and why) and
//                   correction
//   scene.yaml      created, or updated with the log, the trajectory and the library (if given)
// written as one generation of the folder (io/generation.h): a kill, a full disk or an error
// leaves the old scene or the new one, never a mix. Every input is checked before the first
// frame; the map starts at the first frame with depth.
// With refine_poses (logs only: a stream's frames are gone), a final pass re-reads every fused
// frame and refines its pose against the finished map (refine_poses.h) before writing; a frame
// whose refinement fails the tracking gates keeps its fused pose.
// Progress, pausing, resetting and stopping go through a FuseObserver.
#include <cstddef>
#include <functional>
#include <string>

#include "core/capture/frame_stream.h"
#include "core/fusion/fusion_config.h"
#include "core/fusion/fusion_engine.h"
#include "core/fusion/refine_poses.h"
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
  // The final pass against the finished map (`vklabel fuse --refine-poses`, docs/fusion.md).
  bool refine_poses = false;
  RefineOptions refine;
};

struct StreamJobOptions {
  // The log scene.yaml names: the replayed log, or the recording the stream is written to.
  std::string log;
  std::string scene, library;  // as FuseJobOptions
  int downsample = 1;          // applied on the job's thread (a sensor delivers full frames)
  int expected_frames = -1;    // for progress only (a replayed log's range); -1: unknown
  FusionConfig config;
};

struct FuseResult {
  Intrinsics K;              // as fused, after downsampling
  int first_frame = 0;       // the log frame of the first pose (frames before it had no depth to start a map)
  size_t frames = 0;         // the trajectory's poses: log frames first_frame..first_frame + frames - 1 for a log
  size_t fused = 0;          // frames fused (a log: all of them; a stream: the poses less the interpolated)
  size_t log_frames = 0;     // in the log (a stream: frames it delivered)
  int lost = 0, loops = 0;   // lost frames, loop-closure events
  size_t skipped = 0;        // stream frames not fused (fusion behind or paused), in trajectory.txt interpolated
  size_t surfels = 0;        // in map.ply
  // The refinement pass (FuseJobOptions::refine_poses): frames refined, frames that failed the
  // tracking gates and kept their fused pose, the mean correction of the refined ones, and the
  // pass's wall time per frame (reading the frame included).
  bool refined_poses = false;
  size_t refined = 0, refine_kept = 0;
  double refine_mean_correction_m = 0.0, refine_ms_per_frame = 0.0;
  bool stopped = false;      // the observer asked to stop
  capture::StreamStats stream;  // a stream's counts at the end
};

// What a stream job reports after each fused frame, on the job's thread.
struct StreamProgress {
  const FrameResult& result;
  const Frame& frame;           // as fused (downsampled)
  const FusionEngine& engine;   // the map so far: read it (downloadMap) on this thread only
  double latency_ms = 0;        // from the frame's arrival to its pose
  size_t skipped = 0;           // frames of this run not fused so far
  capture::StreamStats stats;   // the stream's counts
};

class FuseObserver {
 public:
  virtual ~FuseObserver() = default;
  // The log is open: where its camera came from (cameraOrigin) and, when format defaults stand in
  // for a missing camera file, the warning to show (cameraWarning). Logs only.
  virtual void logOpened(const io::FrameSource& log) { (void)log; }
  // The input is open (log_frames frames, -1 cast for a stream of unknown length), the engine
  // set up for K, the scene folder exists.
  virtual void started(size_t log_frames, const Intrinsics& K) {
    (void)log_frames;
    (void)K;
  }
  // Streams: after each fused frame, before frameDone.
  virtual void streamProgress(const StreamProgress& progress) { (void)progress; }
  // After each fused frame, the done-th of total (-1: unknown); false stops the job, which then
  // writes what was fused so far.
  virtual bool frameDone(const FrameResult& result, int done, int total) = 0;
  // Logs with refine_poses: after each refined frame, the done-th of total; false stops the job,
  // which then writes the fused trajectory, none of it refined.
  virtual bool refineDone(const PoseRefinement& refinement, int done, int total) {
    (void)refinement;
    (void)done;
    (void)total;
    return true;
  }
  // Streams, polled before each frame: while paused, frames are taken and not fused (skipped,
  // as when fusion falls behind); reset (read once) starts a new map from the next frame,
  // dropping what was fused.
  virtual bool paused() { return false; }
  virtual bool takeReset() { return false; }
  // Streams, polled before each frame: true writes the scene as it is now (the save key).
  virtual bool takeSave() { return false; }
};

// Runs the job; observer may be null. Throws vklabel::Error on bad input (an unreadable log or
// scene.yaml, a start past its end, a folder another command is writing) and when no frame has
// depth. An error at frame N (a frame that cannot be read) writes the frames fused before it as
// the scene, then throws, saying so.
FuseResult fuseLog(const gpu::Context& ctx, const FuseJobOptions& options, FuseObserver* observer = nullptr);

// Fuses the stream's frames until it ends (or the observer stops the job: the stream is stopped)
// and writes the scene. `recorder`, when given, is attached to the stream and sees every frame it
// delivers, fused or not. Throws what the stream throws (a device failure) after writing the
// scene so far, when at least one frame was fused.
FuseResult fuseStream(const gpu::Context& ctx, capture::FrameStream& stream, const StreamJobOptions& options,
                      FuseObserver* observer = nullptr, capture::FrameSink* recorder = nullptr);

// The log's intrinsics as fused at 1/downsample resolution.
Intrinsics fusedIntrinsics(const io::FrameSource& log, int downsample);
Intrinsics fusedIntrinsics(const Intrinsics& K, int downsample);
// What the job's frame reader applies to each frame for `downsample` (empty for 1).
std::function<Frame(Frame)> downsampler(int downsample);

}  // namespace vklabel::fusion
