#pragma once
// The log frames that see a clicked point, as more evidence for 1-click than the map alone: a
// fused map smooths and may drop surfels of an object seen only briefly, and one frame shows one
// side. The frames whose camera sees the click (inside the image, its depth there at the click's
// distance: not occluded) are back-projected through their trajectory poses around the click, and
// their camera centres become viewpoints of the visibility reasoning (SceneVisibility).
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/align/cloud.h"
#include "core/types/trajectory.h"

namespace vklabel::align {

// How the views join the cloud near the click.
enum class ViewMerge {
  Holes,   // only where the map has no surface (raw depth is noisier than the fused map)
  Merge,   // every view point beside the map's own
  Replace  // the views alone: the fit then sits on the frames the labels are rendered into
};

struct ClickViewOptions {
  size_t max_frames = 8;    // frames used, spread over those that see the click
  size_t candidates = 64;   // frames examined, evenly spaced over the log
  // Median depth at the click's pixel (3x3) within this of the click's distance: seen. Less than the
  // thickness of thin objects, whose top face hides their far side from cameras behind them.
  double seen_margin_m = 0.01;
  DepthCloudOptions depth;
  ViewMerge merge = ViewMerge::Holes;
};

// "holes", "merge", "replace" -> ViewMerge; anything else throws, naming `option`.
ViewMerge parseViewMerge(const std::string& text, const std::string& option);

// Indices of the frames (of `log`, posed by `trajectory`, named `trajectory_path` in errors) that
// see `click_world`, at most max_frames, evenly spread over those found, in log order.
std::vector<size_t> framesSeeing(io::FrameSource& log, const Trajectory& trajectory,
                                 const std::string& trajectory_path, const Eigen::Vector3d& click_world,
                                 const ClickViewOptions& options = {});

// The points within radius_m of the click from those frames (cloudFromDepth through their poses),
// with the frames' camera centres as viewpoints. Empty when no frame sees the click.
SceneCloud clickViewCloud(io::FrameSource& log, const Trajectory& trajectory, const std::string& trajectory_path,
                          const Eigen::Vector3d& click_world, double radius_m, const ClickViewOptions& options = {});

// `cloud` (the map, a mesh cloud) with the views added: within radius_m of the click the two are
// combined as options.merge says (the views on a voxel_m grid), elsewhere the cloud stays as it is. Colours are kept only where both
// have them. *frames_used receives the number of frames (may be null).
SceneCloud addClickViews(const scene::Scene& scene, const SceneCloud& cloud, const Eigen::Vector3d& click_world,
                         double radius_m, double voxel_m, const ClickViewOptions& options = {},
                         size_t* frames_used = nullptr);

}  // namespace vklabel::align
