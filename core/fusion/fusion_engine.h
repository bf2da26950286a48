#pragma once
// Dense surfel fusion (ElasticFusion-style, Whelan et al. RSS'15 / IJRR'16) on Vulkan compute.
// One public method runs the stages in a fixed order for each frame:
//   preprocess -> track (against the prediction from the last frame; when lost, relocalise
//   against the fern keyframes) -> fuse -> predict -> loop closure (local, else global).
// World frame = the first camera. A lost frame is reported and not fused. Loop closure deforms
// the map and every earlier pose: trajectory() holds the corrected poses.
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/fusion/fusion_config.h"
#include "core/fusion/loop/loop_closure.h"
#include "core/gpu/context.h"
#include "core/types/frame.h"
#include "core/types/surfel_map.h"

namespace vklabel::fusion {

enum class TrackingStatus { First, Tracked, Lost, Relocalised };
const char* statusName(TrackingStatus s);

struct FrameResult {
  int index = 0;
  double timestamp = 0.0;
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  TrackingStatus status = TrackingStatus::First;
  std::string lost_reason;
  double icp_rmse_m = 0.0;
  double inlier_fraction = 0.0;
  uint64_t inliers = 0;
  double condition = 0.0;
  std::array<uint32_t, 3> track_steps{};  // Gauss-Newton steps applied per pyramid level (0: finest)
  uint32_t surfels = 0;
  uint32_t added = 0, removed = 0;
  bool map_full = false;
  // Wall time per step (docs/fusion.md, "Submissions"): ms_preprocess the submission that
  // preprocesses and tracks; ms_track reading its result (and relocalisation); ms_fuse the
  // index splat, fusion, cleanup and the tracking prediction; ms_predict a second splat
  // (reuse_fusion_splat off).
  double ms_preprocess = 0, ms_track = 0, ms_fuse = 0, ms_predict = 0;
  double ms_loop = 0;  // loop-closure checks and events (all attempts of this frame)
  LoopEvent loop;      // kind None: no loop closed (loop.rejected says why an attempt failed)
  bool keyframe = false;  // stored in the fern database
};

// The map copied off the GPU as it lies there: the cheap part of FusionEngine::downloadMap.
// decode(), the part that costs (a few ms per 100 k surfels), may run on any thread, so that a
// live view does not hold up fusion with it.
class MapSnapshot {
 public:
  SurfelMap decode() const;  // in creation order
  size_t size() const { return words_.size() / kWordsPerSurfel; }

 private:
  friend class FusionEngine;
  static constexpr size_t kWordsPerSurfel = 8;  // layout::Surfel, 32 bytes
  std::vector<uint32_t> words_;
};

class FusionEngine {
 public:
  FusionEngine(const gpu::Context& ctx, const Intrinsics& K, const FusionConfig& config = {});
  ~FusionEngine();
  FusionEngine(const FusionEngine&) = delete;
  FusionEngine& operator=(const FusionEngine&) = delete;

  FrameResult processFrame(const Frame& frame);

  uint32_t surfelCount() const;
  SurfelMap downloadMap() const { return snapshotMap().decode(); }  // in creation order
  MapSnapshot snapshotMap() const;
  // T_world_camera of every processed frame, corrected by all loop closures so far (lost
  // frames hold the last tracked pose, deformed with it).
  const std::vector<Eigen::Isometry3d>& trajectory() const;
  size_t keyframes() const;
  const FusionConfig& config() const { return config_; }
  static constexpr size_t kBytesPerSurfel = 32;

 private:
  struct Impl;
  FusionConfig config_;
  std::unique_ptr<Impl> impl_;
};

// Binary little-endian PLY: x y z nx ny nz red green blue radius confidence (MeshLab,
// CloudCompare, Open3D read it).
void writeSurfelPly(const std::string& path, const SurfelMap& map, float min_confidence = 0.0f);

}  // namespace vklabel::fusion
