#include "core/fusion/fuse_job.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "core/io/frame_ops.h"
#include "core/io/frame_prefetcher.h"
#include "core/io/files.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"
#include "core/types/trajectory.h"

namespace vklabel::fusion {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCsvHeader =
    "frame,timestamp,status,icp_rmse_m,inlier_fraction,inliers,condition,surfels,added,removed,map_full,"
    "ms_preprocess,ms_track,ms_fuse,ms_predict,ms_loop,loop,loop_deformed,loop_correction_mm,loop_correction_deg,"
    "loop_constraints,loop_ms,keyframe,lost_reason,loop_note\n";

std::string csvLine(const FrameResult& r) {
  char line[768];
  std::snprintf(line, sizeof(line),
                "%d,%.6f,%s,%.6f,%.4f,%llu,%.3g,%u,%u,%u,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%s,%d,%.2f,%.3f,%u,%.2f,%d,%s,%s\n",
                r.index, r.timestamp, statusName(r.status), r.icp_rmse_m, r.inlier_fraction,
                (unsigned long long)r.inliers, r.condition, r.surfels, r.added, r.removed, r.map_full ? 1 : 0,
                r.ms_preprocess, r.ms_track, r.ms_fuse, r.ms_predict, r.ms_loop, loopKindName(r.loop.kind),
                r.loop.deformed ? 1 : 0, 1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.constraints,
                r.loop.ms, r.keyframe ? 1 : 0, r.lost_reason.c_str(), r.loop.rejected.c_str());
  return line;
}

// scene.yaml: an existing one keeps what later stages wrote; the log, trajectory and library are set.
void updateScene(const fs::path& dir, const std::string& log, const std::string& library) {
  scene::Scene s;
  if (fs::exists(dir / "scene.yaml")) s = scene::loadScene(dir.string());
  s.folder = fs::absolute(dir).lexically_normal().string();
  s.files.log = fs::absolute(log).lexically_normal().string();
  s.files.trajectory = "trajectory.txt";
  if (!library.empty()) s.files.library = fs::absolute(library).lexically_normal().string();
  scene::saveScene(s);
}

}  // namespace

Intrinsics fusedIntrinsics(const io::FrameSource& log, int downsample) {
  Frame probe;
  probe.intrinsics = log.camera().intrinsics;
  probe.depth = ImageF32(probe.intrinsics.width, probe.intrinsics.height);
  return io::downsampleFrame(probe, downsample).intrinsics;
}

std::function<Frame(Frame)> downsampler(int downsample) {
  if (downsample == 1) return {};
  return [downsample](Frame f) { return io::downsampleFrame(std::move(f), downsample); };
}

FuseResult fuseLog(const gpu::Context& ctx, const FuseJobOptions& o, FuseObserver* observer) {
  VKL_CHECK(o.start >= 0) << "--start " << o.start << ": expected a frame number >= 0";
  VKL_CHECK(o.frames > 0 || o.frames == -1)
      << "--frames " << o.frames << ": expected a positive number of frames (leave it out for the whole log)";
  auto log = io::openLog(o.log, o.log_options);
  VKL_CHECK(o.library.empty() || fs::is_regular_file(o.library))
      << o.library << ": object library not found (make one with 'vklabel library init')";
  if (observer) observer->logOpened(*log);
  FuseResult result;
  result.K = fusedIntrinsics(*log, o.downsample);
  FusionEngine engine(ctx, result.K, o.config);
  fs::create_directories(o.scene);
  if (observer) observer->started(log->size(), result.K);
  const int total = int(log->size());
  result.log_frames = log->size();
  VKL_CHECK(o.start < total) << log->path() << ": start frame " << o.start << " but the log has " << total
                             << " frames";
  const int end = o.frames < 0 ? total : std::min(total, o.start + o.frames);
  std::ostringstream csv;
  csv << kCsvHeader;
  std::vector<double> timestamps;
  {  // the reader thread ends before the files are written
    io::FramePrefetcher frames(*log, size_t(o.start), size_t(end), 4, downsampler(o.downsample));
    for (int i = o.start; i < end && !result.stopped; ++i) {
      const FrameResult r = engine.processFrame(frames.next());
      timestamps.push_back(r.timestamp);
      result.lost += r.status == TrackingStatus::Lost;
      result.loops += r.loop.kind != LoopKind::None;
      csv << csvLine(r);
      result.stopped = observer && !observer->frameDone(r, i - o.start + 1, end - o.start);
    }
  }
  // The trajectory as corrected by every loop closure (not the poses as first tracked).
  Trajectory traj;
  const auto& corrected = engine.trajectory();
  for (size_t i = 0; i < timestamps.size(); ++i) traj.poses.push_back({timestamps[i], corrected[i]});
  VKL_CHECK(!traj.empty()) << "fuse: no frame was processed";
  result.frames = traj.size();
  const fs::path dir(o.scene);
  io::writeTumTrajectory((dir / "trajectory.txt").string(), traj);
  const std::string csv_text = csv.str();
  io::writeFileAtomic((dir / "fusion_log.csv").string(), csv_text.data(), csv_text.size());
  const SurfelMap map = engine.downloadMap();
  writeSurfelPly((dir / "map.ply").string(), map);
  result.surfels = map.surfels.size();
  updateScene(dir, o.log, o.library);
  return result;
}

}  // namespace vklabel::fusion
