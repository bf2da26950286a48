#include "core/fusion/fuse_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "core/fusion/detail/fuse_output.h"
#include "core/io/frame_ops.h"
#include "core/io/frame_prefetcher.h"
#include "core/io/generation.h"
#include "core/types/error.h"
#include "core/types/trajectory.h"

namespace vklabel::fusion {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCsvHeader =
    "frame,timestamp,status,icp_rmse_m,inlier_fraction,inliers,condition,surfels,added,removed,map_full,"
    "ms_preprocess,ms_track,ms_fuse,ms_predict,ms_loop,loop,loop_deformed,loop_correction_mm,loop_correction_deg,"
    "loop_constraints,loop_ms,keyframe,lost_reason,loop_note,refine,refine_mm,refine_deg\n";

std::string csvLine(const FrameResult& r) {
  char line[768];
  std::snprintf(line, sizeof(line),
                "%d,%.6f,%s,%.6f,%.4f,%llu,%.3g,%u,%u,%u,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%s,%d,%.2f,%.3f,%u,%.2f,%d,%s,%s",
                r.index, r.timestamp, statusName(r.status), r.icp_rmse_m, r.inlier_fraction,
                (unsigned long long)r.inliers, r.condition, r.surfels, r.added, r.removed, r.map_full ? 1 : 0,
                r.ms_preprocess, r.ms_track, r.ms_fuse, r.ms_predict, r.ms_loop, loopKindName(r.loop.kind),
                r.loop.deformed ? 1 : 0, 1e3 * r.loop.correction_m, r.loop.correction_deg, r.loop.constraints,
                r.loop.ms, r.keyframe ? 1 : 0, r.lost_reason.c_str(), r.loop.rejected.c_str());
  return line;
}

// The refinement's cells (refine_poses): "refined" and the correction, or "kept (why)"; empty
// for a frame not refined (lost, skipped, or no refinement pass).
std::string refineCells(const std::optional<PoseRefinement>& r) {
  if (!r) return ",,,";
  char cells[160];
  std::snprintf(cells, sizeof(cells), ",%s%s%s,%.3f,%.4f", r->refined ? "refined" : "kept (",
                r->refined ? "" : r->kept_reason.c_str(), r->refined ? "" : ")", 1e3 * r->correction_m,
                r->correction_deg);
  return cells;
}

// A frame that was not fused: status `skipped`, the map's size, why in lost_reason.
std::string skippedLine(int index, double timestamp, uint32_t surfels, const char* why) {
  char line[256];
  std::snprintf(line, sizeof(line), "%d,%.6f,skipped,0,0,0,0,%u,0,0,0,0,0,0,0,0,,0,0,0,0,0,0,%s,", index, timestamp,
                surfels, why);
  return line;
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  return T;
}

// One run of the engine over frames in order, and the scene it writes: the per-frame step
// `fuse` and `scan` share.
class Run {
 public:
  Run(const gpu::Context& ctx, const Intrinsics& K, const FusionConfig& config) : ctx_(ctx), K_(K), config_(config) {
    reset();
  }

  void reset() {
    engine_.reset();  // its GPU memory goes before the new engine's is allocated
    engine_ = std::make_unique<FusionEngine>(ctx_, K_, config_);
    rows_.clear();
    refinements_.clear();
    fused_ = lost_ = loops_ = 0;
    skipped_ = 0;
  }

  const FrameResult& fuse(const Frame& frame) {
    last_ = engine_->processFrame(frame);
    rows_.push_back(
        {last_.index, last_.timestamp, int(fused_++), last_.status == TrackingStatus::Lost, csvLine(last_)});
    lost_ += last_.status == TrackingStatus::Lost;
    loops_ += last_.loop.kind != LoopKind::None;
    return last_;
  }

  void skip(int index, double timestamp, const char* why) {
    rows_.push_back({index, timestamp, -1, false, skippedLine(index, timestamp, engine_->surfelCount(), why)});
    ++skipped_;
  }

  const FusionEngine& engine() const { return *engine_; }
  size_t fused() const { return fused_; }
  size_t skipped() const { return skipped_; }

  // The frames a refinement pass refines: those fused (not lost), as (log frame, pose index).
  std::vector<std::pair<int, size_t>> refinable() const {
    std::vector<std::pair<int, size_t>> out;
    for (const Row& r : rows_)
      if (r.pose >= 0 && !r.lost) out.emplace_back(r.index, size_t(r.pose));
    return out;
  }
  // The refinement of pose `pose`: its refined (or kept) pose replaces the engine's when written.
  void setRefinement(size_t pose, PoseRefinement refinement) {
    refinements_.resize(fused_);
    refinements_[pose] = std::move(refinement);
  }
  void clearRefinements() { refinements_.clear(); }

  // Writes the scene as one new generation of the folder; rows before the first and after the
  // last fused frame have no pose.
  void write(const std::string& dir, const std::string& log, const std::string& library, FuseResult& result) const {
    io::Generation generation(dir);
    write(generation, log, library, result);
  }
  void write(io::Generation& generation, const std::string& log, const std::string& library,
             FuseResult& result) const {
    const auto& corrected = engine_->trajectory();
    const auto refinement = [&](int pose) -> const std::optional<PoseRefinement>& {
      static const std::optional<PoseRefinement> none;
      return pose >= 0 && size_t(pose) < refinements_.size() ? refinements_[size_t(pose)] : none;
    };
    const auto poseOf = [&](int pose) {
      const auto& r = refinement(pose);
      return r ? r->T_world_camera : corrected[size_t(pose)];
    };
    std::vector<size_t> fused_rows;
    for (size_t i = 0; i < rows_.size(); ++i)
      if (rows_[i].pose >= 0) fused_rows.push_back(i);
    VKL_CHECK(!fused_rows.empty()) << "fuse: no frame was processed";
    Trajectory traj;
    std::ostringstream csv;
    csv << kCsvHeader;
    for (size_t k = 0; k < fused_rows.size(); ++k) {
      const Row& a = rows_[fused_rows[k]];
      traj.poses.push_back({a.timestamp, poseOf(a.pose)});
      if (k + 1 == fused_rows.size()) break;
      const Row& b = rows_[fused_rows[k + 1]];
      for (size_t i = fused_rows[k] + 1; i < fused_rows[k + 1]; ++i) {
        const double span = b.timestamp - a.timestamp;
        const double s = span > 0 ? std::clamp((rows_[i].timestamp - a.timestamp) / span, 0.0, 1.0) : 0.0;
        traj.poses.push_back({rows_[i].timestamp, interpolate(poseOf(a.pose), poseOf(b.pose), s)});
      }
    }
    for (const Row& r : rows_) csv << r.csv << refineCells(refinement(r.pose)) << '\n';
    result.frames = traj.size();
    result.fused = fused_;
    result.lost = lost_;
    result.loops = loops_;
    result.skipped = skipped_;
    result.first_frame = rows_[fused_rows.front()].index;
    const std::string csv_text = csv.str();
    const SurfelMap map = engine_->downloadMap();
    detail::writeScene(generation, {traj, csv_text, map, log, library});
    result.surfels = map.surfels.size();
  }

 private:
  struct Row {
    int index;
    double timestamp;
    int pose;  // index into the engine's trajectory; -1: not fused
    bool lost;
    std::string csv;  // the row's cells before the refinement's, no line end
  };
  const gpu::Context& ctx_;
  const Intrinsics K_;
  const FusionConfig config_;
  std::unique_ptr<FusionEngine> engine_;
  std::vector<Row> rows_;
  std::vector<std::optional<PoseRefinement>> refinements_;  // by pose index; empty: none
  FrameResult last_;
  size_t fused_ = 0, skipped_ = 0;
  int lost_ = 0, loops_ = 0;
};

// A frame for the loop: from a log, or from a stream with its arrival time.
struct Input {
  Frame frame;
  std::optional<capture::Clock::time_point> arrival;
};

// The per-frame loop. `next` returns the next frame (nullopt at the end), having listed in the
// run the frames skipped before it; `stream` is set for stream jobs (pause, reset, save, progress).
void fuseFrames(Run& run, const std::function<std::optional<Input>(Run&)>& next, FuseObserver* observer, int total,
                capture::FrameStream* stream, const std::function<void(const Run&)>& save, FuseResult& result) {
  while (true) {
    if (stream && observer && observer->takeReset()) run.reset();
    if (stream && observer && observer->takeSave() && run.fused() > 0) save(run);
    std::optional<Input> in = next(run);
    if (!in) return;
    if (stream && observer && observer->paused()) {
      run.skip(in->frame.index, in->frame.timestamp, "paused");
      continue;
    }
    if (run.fused() == 0 && !detail::canStartMap(in->frame)) {
      run.skip(in->frame.index, in->frame.timestamp, "no depth to start the map");
      continue;
    }
    const FrameResult& r = run.fuse(in->frame);
    if (stream && observer) {
      const double latency_ms =
          in->arrival ? std::chrono::duration<double, std::milli>(capture::Clock::now() - *in->arrival).count() : 0.0;
      observer->streamProgress({r, in->frame, run.engine(), latency_ms, run.skipped(), stream->stats()});
    }
    if (observer && !observer->frameDone(r, int(run.fused()), total)) {
      result.stopped = true;
      if (stream) stream->stop();
      return;
    }
  }
}

// Between the stream and the recorder: notes every delivered frame, so that the frames the
// consumer never took are listed with their timestamps, and passes each on.
class DeliveredFrames final : public capture::FrameSink {
 public:
  explicit DeliveredFrames(capture::FrameSink* recorder) : recorder_(recorder) {}
  void push(const capture::StreamFrame& f) override {
    {
      std::lock_guard lock(mutex_);
      delivered_.emplace_back(f.frame.index, f.frame.timestamp);
    }
    if (recorder_) recorder_->push(f);
  }
  // The frames delivered before `index` and not yet listed, oldest first; forgets `index` too.
  std::vector<std::pair<int, double>> before(int index) {
    std::lock_guard lock(mutex_);
    std::vector<std::pair<int, double>> out;
    while (!delivered_.empty() && delivered_.front().first <= index) {
      if (delivered_.front().first < index) out.push_back(delivered_.front());
      delivered_.pop_front();
    }
    return out;
  }

 private:
  capture::FrameSink* const recorder_;
  std::mutex mutex_;
  std::deque<std::pair<int, double>> delivered_;
};

// The final pass (FuseJobOptions::refine_poses): every fused frame read again, as fused, and its
// pose refined against the finished map. Stopped by the observer: no pose is refined.
void refinePoses(const gpu::Context& ctx, Run& run, io::FrameSource& log, const io::PrefetchOptions& reading,
                 const FuseJobOptions& o, FuseObserver* observer, FuseResult& result) {
  const std::vector<std::pair<int, size_t>> targets = run.refinable();
  if (targets.empty()) return;
  const auto t0 = std::chrono::steady_clock::now();
  const PoseRefiner refiner(ctx, o.config, result.K, run.engine().downloadMap(), o.refine);
  const auto& fused = run.engine().trajectory();
  io::FramePrefetcher frames(log, size_t(targets.front().first), size_t(targets.back().first) + 1, reading);
  double correction_m = 0;
  size_t done = 0;
  for (int index = targets.front().first; done < targets.size(); ++index) {
    const Frame f = frames.next();
    if (index != targets[done].first) continue;  // not fused
    const size_t pose = targets[done].second;
    PoseRefinement r = refiner.run(f, fused[pose]);
    ++done;
    if (r.refined) {
      ++result.refined;
      correction_m += r.correction_m;
    } else {
      ++result.refine_kept;
    }
    const bool go_on = !observer || observer->refineDone(r, int(done), int(targets.size()));
    run.setRefinement(pose, std::move(r));
    if (!go_on) {
      run.clearRefinements();
      result.refined = result.refine_kept = 0;
      result.stopped = true;
      return;
    }
  }
  result.refined_poses = true;
  result.refine_mean_correction_m = result.refined ? correction_m / double(result.refined) : 0.0;
  result.refine_ms_per_frame =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / double(done);
}

}  // namespace

Intrinsics fusedIntrinsics(const Intrinsics& K, int downsample) {
  Frame probe;
  probe.intrinsics = K;
  probe.depth = ImageF32(K.width, K.height);
  return io::downsampleFrame(probe, downsample).intrinsics;
}

Intrinsics fusedIntrinsics(const io::FrameSource& log, int downsample) {
  return fusedIntrinsics(log.camera().intrinsics, downsample);
}

std::function<Frame(Frame)> downsampler(int downsample) {
  if (downsample == 1) return {};
  return [downsample](Frame f) { return io::downsampleFrame(std::move(f), downsample); };
}

FuseResult fuseLog(const gpu::Context& ctx, const FuseJobOptions& o, FuseObserver* observer) {
  VKL_CHECK(o.start >= 0) << "--start " << o.start << ": expected a frame number >= 0";
  VKL_CHECK(o.frames > 0 || o.frames == -1)
      << "--frames " << o.frames << ": expected a positive number of frames (leave it out for the whole log)";
  // Every input is checked before the first frame, and the scene folder locked for writing: an
  // error found after minutes of fusion would otherwise lose them.
  detail::checkSceneFile(o.scene);
  auto log = io::openLog(o.log, o.log_options);
  VKL_CHECK(o.library.empty() || fs::is_regular_file(o.library))
      << o.library << ": object library not found (make one with 'vklabel library init')";
  const int total = int(log->size());
  VKL_CHECK(o.start < total) << log->path() << ": start frame " << o.start << " but the log has " << total
                             << " frames";
  log->read(size_t(o.start));  // the first frame decodes
  io::Generation generation(o.scene);
  if (observer) observer->logOpened(*log);
  FuseResult result;
  result.K = fusedIntrinsics(*log, o.downsample);
  Run run(ctx, result.K, o.config);
  if (observer) observer->started(log->size(), result.K);
  result.log_frames = log->size();
  const int end = o.frames < 0 ? total : std::min(total, o.start + o.frames);
  // Decoding is the wall-time floor of a GPU run, so every core decodes; on a CPU device the
  // fusion kernels need the cores, and one reader thread keeps out of their way.
  const bool cpu_device = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  const size_t cores = std::max(1u, std::thread::hardware_concurrency());
  const io::PrefetchOptions reading{.depth = cpu_device ? 4 : 2 * cores,
                                    .threads = cpu_device ? 1 : cores,
                                    .transform = downsampler(o.downsample),
                                    .open = [&] { return io::openLog(o.log, o.log_options); }};
  try {  // the reader thread ends before the files are written
    io::FramePrefetcher frames(*log, size_t(o.start), size_t(end), reading);
    int i = o.start;
    fuseFrames(run, [&](Run&) -> std::optional<Input> {
      if (i == end) return std::nullopt;
      ++i;
      return Input{frames.next(), std::nullopt};
    }, observer, end - o.start, nullptr, {}, result);
  } catch (const Error& e) {
    if (run.fused() == 0) throw;  // the scene stays as it was
    run.write(generation, o.log, o.library, result);
    VKL_FAIL() << e.what() << "; " << o.scene << ": saved the " << result.frames << " frames fused before it (log frames "
               << result.first_frame << ":" << result.first_frame + int(result.frames) << ")";
  }
  VKL_CHECK(run.fused() > 0) << log->path() << ": no frame of " << o.start << ":" << end
                             << " has depth to start a map (each has under 1% valid depth pixels); "
                                "check the log's depth images and its depth scale";
  if (o.refine_poses && !result.stopped) {
    try {
      refinePoses(ctx, run, *log, reading, o, observer, result);
    } catch (const Error& e) {  // the fused scene is still worth its minutes
      run.clearRefinements();
      run.write(generation, o.log, o.library, result);
      VKL_FAIL() << e.what() << "; " << o.scene << ": saved the fused scene, its poses not refined";
    }
  }
  run.write(generation, o.log, o.library, result);
  return result;
}

FuseResult fuseStream(const gpu::Context& ctx, capture::FrameStream& stream, const StreamJobOptions& o,
                      FuseObserver* observer, capture::FrameSink* recorder) {
  VKL_CHECK(o.library.empty() || fs::is_regular_file(o.library))
      << o.library << ": object library not found (make one with 'vklabel library init')";
  detail::checkSceneFile(o.scene);
  { io::Generation writable(o.scene); }  // each save is a generation of its own: none is held while fusing
  FuseResult result;
  result.K = fusedIntrinsics(stream.camera().intrinsics, o.downsample);
  Run run(ctx, result.K, o.config);
  if (observer) observer->started(size_t(o.expected_frames), result.K);
  DeliveredFrames delivered(recorder);
  stream.attach(&delivered);
  const auto down = downsampler(o.downsample);
  std::exception_ptr error;
  try {
    fuseFrames(run, [&](Run& r) -> std::optional<Input> {
      std::optional<capture::StreamFrame> f = stream.next();
      if (!f) return std::nullopt;
      for (const auto& [index, timestamp] : delivered.before(f->frame.index)) r.skip(index, timestamp, "fusion behind");
      return Input{down ? down(std::move(f->frame)) : std::move(f->frame), f->arrival};
    }, observer, o.expected_frames, &stream, [&](const Run& r) {
      FuseResult saved;
      r.write(o.scene, o.log, o.library, saved);
    }, result);
  } catch (const Error&) {
    error = std::current_exception();
  }
  // The recorder keeps every frame until the caller stops the stream; `delivered` goes now.
  stream.attach(recorder);
  result.stream = stream.stats();
  result.log_frames = size_t(result.stream.received);
  if (error && run.fused() == 0) std::rethrow_exception(error);
  run.write(o.scene, o.log, o.library, result);
  if (error) std::rethrow_exception(error);
  return result;
}

}  // namespace vklabel::fusion
