#include "core/align/views.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <unordered_set>

#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

constexpr double kHoleCell_m = 0.01;  // about two Kinect depth-noise sigmas at 1.5 m

// Up to `count` of `items`, evenly spread, in order.
std::vector<size_t> spread(const std::vector<size_t>& items, size_t count) {
  if (items.size() <= count) return items;
  std::vector<size_t> out;
  for (size_t k = 0; k < count; ++k) out.push_back(items[count == 1 ? 0 : k * (items.size() - 1) / (count - 1)]);
  return out;
}

// Where the click falls in a camera (pixel, depth), when in front of it and inside the image.
bool project(const Intrinsics& K, const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d& p_world,
             int margin_px, int* u, int* v, double* z) {
  const Eigen::Vector3d p = T_world_camera.inverse() * p_world;
  if (p.z() < 0.05) return false;
  *u = int(std::lround(K.fx * p.x() / p.z() + K.cx));
  *v = int(std::lround(K.fy * p.y() / p.z() + K.cy));
  *z = p.z();
  return *u >= margin_px && *v >= margin_px && *u < K.width - margin_px && *v < K.height - margin_px;
}

struct PosedFrame {
  size_t index;
  Eigen::Isometry3d T_world_camera;
};

// The frames that see the click, posed. A frame without a pose (a trajectory of part of the log)
// is not a view.
std::vector<PosedFrame> posedFramesSeeing(io::FrameSource& log, const Trajectory& traj, const std::string& traj_path,
                                          const Eigen::Vector3d& click, const ClickViewOptions& o,
                                          std::vector<Frame>* frames) {
  const Intrinsics& K = log.camera().intrinsics;
  std::vector<size_t> all(log.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<size_t> in_image;
  std::vector<Eigen::Isometry3d> poses(log.size());
  for (size_t i : spread(all, std::max<size_t>(1, o.candidates))) {
    try {
      poses[i] = poseOfFrame(traj, log, i, traj_path);
    } catch (const Error&) {
      continue;
    }
    int u, v;
    double z;
    if (project(K, poses[i], click, 2, &u, &v, &z)) in_image.push_back(i);
  }
  // Reading frames is the cost: read a few more than needed (some are occluded), spread out.
  std::vector<PosedFrame> seen;
  for (size_t i : spread(in_image, 3 * std::max<size_t>(1, o.max_frames))) {
    Frame f = log.read(i);
    int u, v;
    double z;
    if (!project(f.intrinsics, poses[i], click, 2, &u, &v, &z)) continue;
    // The median valid depth of the 3x3 window at the click's distance: not occluded (one noisy or
    // flying pixel at an edge does not decide it).
    std::vector<float> window;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const float d = f.depth.at(u + du, v + dv);
        if (std::isfinite(d) && d > 0) window.push_back(d);
      }
    if (window.size() < 5) continue;
    std::nth_element(window.begin(), window.begin() + long(window.size() / 2), window.end());
    if (std::abs(double(window[window.size() / 2]) - z) > o.seen_margin_m) continue;
    seen.push_back({i, poses[i]});
    if (frames) frames->push_back(std::move(f));
  }
  if (seen.size() <= o.max_frames) return seen;
  std::vector<size_t> order(seen.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::vector<PosedFrame> kept;
  std::vector<Frame> kept_frames;
  for (size_t k : spread(order, o.max_frames)) {
    kept.push_back(seen[k]);
    if (frames) kept_frames.push_back(std::move((*frames)[k]));
  }
  if (frames) *frames = std::move(kept_frames);
  return kept;
}

// Cell key of a point on a grid of `cell_m` (21 bits per axis: +-10 km at 1 cm).
int64_t cellKey(const Eigen::Vector3f& p, double cell_m, int dx = 0, int dy = 0, int dz = 0) {
  auto axis = [&](float x, int d) { return (int64_t(std::floor(x / cell_m)) + d) & 0x1FFFFF; };
  return (axis(p.x(), dx) << 42) | (axis(p.y(), dy) << 21) | axis(p.z(), dz);
}

// The points of `views` farther than about one `cell_m` from every point of `map`: where the map
// has no surface. Raw frame depth is much noisier than the fused map (single Kinect frames: several
// mm at 1.5 m), so it only fills the map's holes and never sits beside the map's own surface.
SceneCloud holesOf(const SceneCloud& map, const SceneCloud& views, double cell_m) {
  std::unordered_set<int64_t> occupied;
  for (const Eigen::Vector3f& p : map.positions) occupied.insert(cellKey(p, cell_m));
  SceneCloud out;
  for (size_t i = 0; i < views.size(); ++i) {
    bool near_map = false;
    for (int d = 0; d < 27 && !near_map; ++d)
      near_map = occupied.count(cellKey(views.positions[i], cell_m, d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1)) > 0;
    if (near_map) continue;
    out.positions.push_back(views.positions[i]);
    out.normals.push_back(views.normals[i]);
    if (!views.colors.empty()) out.colors.push_back(views.colors[i]);
  }
  return out;
}

}  // namespace

ViewMerge parseViewMerge(const std::string& text, const std::string& option) {
  if (text == "holes") return ViewMerge::Holes;
  if (text == "merge") return ViewMerge::Merge;
  if (text == "replace") return ViewMerge::Replace;
  VKL_FAIL() << option << ": '" << text << "' is not a way to add the views; use holes, merge or replace";
}

std::vector<size_t> framesSeeing(io::FrameSource& log, const Trajectory& trajectory,
                                 const std::string& trajectory_path, const Eigen::Vector3d& click_world,
                                 const ClickViewOptions& options) {
  std::vector<size_t> out;
  for (const PosedFrame& f : posedFramesSeeing(log, trajectory, trajectory_path, click_world, options, nullptr))
    out.push_back(f.index);
  return out;
}

SceneCloud clickViewCloud(io::FrameSource& log, const Trajectory& trajectory, const std::string& trajectory_path,
                          const Eigen::Vector3d& click_world, double radius_m, const ClickViewOptions& options) {
  std::vector<Frame> frames;
  const std::vector<PosedFrame> posed =
      posedFramesSeeing(log, trajectory, trajectory_path, click_world, options, &frames);
  SceneCloud out;
  const Eigen::Vector3f c = click_world.cast<float>();
  for (size_t k = 0; k < posed.size(); ++k) {
    const SceneCloud view = cloudFromDepth(frames[k], posed[k].T_world_camera, options.depth);
    for (size_t i = 0; i < view.size(); ++i) {
      if ((view.positions[i] - c).norm() > radius_m) continue;
      out.positions.push_back(view.positions[i]);
      out.normals.push_back(view.normals[i]);
      if (!view.colors.empty()) out.colors.push_back(view.colors[i]);
    }
    out.viewpoints.push_back(posed[k].T_world_camera.translation());
  }
  if (out.colors.size() != out.positions.size()) out.colors.clear();  // some frames without colour
  return out;
}

SceneCloud addClickViews(const scene::Scene& scene, const SceneCloud& cloud, const Eigen::Vector3d& click_world,
                         double radius_m, double voxel_m, const ClickViewOptions& options, size_t* frames_used) {
  if (frames_used) *frames_used = 0;
  const std::string traj_path = scene.path(scene.files.trajectory);
  if (traj_path.empty() || !std::filesystem::exists(traj_path)) return cloud;  // no poses: nothing to add
  io::LogOptions log_options;
  log_options.camera_file = scene.path(scene.files.camera);
  const auto log = io::openLog(scene.path(scene.files.log), log_options);
  const Trajectory traj = io::readTrajectory(traj_path);
  SceneCloud views = clickViewCloud(*log, traj, traj_path, click_world, radius_m, options);
  if (views.empty()) return cloud;
  if (frames_used) *frames_used = views.viewpoints.size();
  // Near the click the views join the map (one point per voxel) as options.merge says; the rest of
  // the map stays as it is, for the fit and the visibility reasoning.
  const bool colours = !cloud.colors.empty() && !views.colors.empty();
  SceneCloud near, rest;
  const Eigen::Vector3f c = click_world.cast<float>();
  for (size_t i = 0; i < cloud.size(); ++i) {
    SceneCloud& to = (cloud.positions[i] - c).norm() <= radius_m ? near : rest;
    to.positions.push_back(cloud.positions[i]);
    to.normals.push_back(cloud.normals[i]);
    if (colours) to.colors.push_back(cloud.colors[i]);
  }
  if (!colours) views.colors.clear();
  const std::vector<Eigen::Vector3d> viewpoints = views.viewpoints;
  views.viewpoints.clear();
  SceneCloud out;
  switch (options.merge) {
    case ViewMerge::Holes:
      out = mergeClouds({near, voxelDownsample(holesOf(near, views, kHoleCell_m), voxel_m), rest});
      break;
    case ViewMerge::Merge: out = mergeClouds({near, voxelDownsample(views, voxel_m), rest}); break;
    case ViewMerge::Replace: out = mergeClouds({voxelDownsample(views, voxel_m), rest}); break;
  }
  out.viewpoints = cloud.viewpoints;
  out.viewpoints.insert(out.viewpoints.end(), viewpoints.begin(), viewpoints.end());
  return out;
}

}  // namespace vklabel::align
