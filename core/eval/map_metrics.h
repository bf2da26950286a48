#pragma once
// Accuracy of a fused surfel map against the true surface, given as an exact depth image seen
// from a known camera pose (vklabel synth writes one per frame; tests ray-cast their scenes).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/surfel_map.h"

namespace vklabel::eval {

struct SurfelToDepthOptions {
  float min_confidence = 0.0f;
  uint32_t min_init_time = 0;  // only surfels created at or after this frame
  double min_depth_m = 0.2;
  // Pixels within edge_px of the border or of a depth jump larger than edge_jump_m are left
  // out: there a surfel's projection may land on the other side of the edge.
  int edge_px = 3;
  double edge_jump_m = 0.03;
};

// For each surfel in front of the camera (T_world_camera, in the map's frame) that projects
// into `depth` (metres, 0 = no surface), the distance to the true surface: the gap along the
// surfel's viewing ray, projected on the surfel normal. Sorted ascending. A second copy of a
// surface, offset by drift, shows up as a heavy upper tail.
std::vector<double> surfelToDepthDistances(const SurfelMap& map, const ImageF32& depth, const Intrinsics& K,
                                           const Eigen::Isometry3d& T_world_camera,
                                           const SurfelToDepthOptions& options = {});

// The q-quantile (q in [0, 1]) of sorted values, nearest rank; +infinity when empty.
double sortedQuantile(const std::vector<double>& sorted, double q);

}  // namespace vklabel::eval
