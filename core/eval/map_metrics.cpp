#include "core/eval/map_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/types/error.h"

namespace vklabel::eval {

std::vector<double> surfelToDepthDistances(const SurfelMap& map, const ImageF32& depth, const Intrinsics& K,
                                           const Eigen::Isometry3d& T_world_camera, const SurfelToDepthOptions& o) {
  VKL_CHECK(depth.width == K.width && depth.height == K.height)
      << "surfel-to-depth: depth image " << depth.width << "x" << depth.height << " for a " << K.width << "x"
      << K.height << " camera";
  // Pixels near a depth jump or without a surface, dilated by edge_px.
  const int w = depth.width, h = depth.height, r = o.edge_px;
  std::vector<uint8_t> edge(size_t(w) * h, 0), bad(size_t(w) * h, 0);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float z = depth.at(u, v);
      bool e = !(z > 0);
      if (u + 1 < w) e = e || std::abs(depth.at(u + 1, v) - z) > o.edge_jump_m;
      if (v + 1 < h) e = e || std::abs(depth.at(u, v + 1) - z) > o.edge_jump_m;
      edge[size_t(v) * w + u] = e;
    }
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      if (!edge[size_t(v) * w + u]) continue;
      for (int y = std::max(0, v - r); y <= std::min(h - 1, v + r); ++y)
        for (int x = std::max(0, u - r); x <= std::min(w - 1, u + r); ++x) bad[size_t(y) * w + x] = 1;
    }
  const Eigen::Isometry3d T_camera_world = T_world_camera.inverse();
  std::vector<double> out;
  for (const SurfelPoint& s : map.surfels) {
    if (s.confidence < o.min_confidence || s.init_time < o.min_init_time) continue;
    const Eigen::Vector3d p = T_camera_world * s.position.cast<double>();
    if (p.z() <= o.min_depth_m) continue;
    const int u = int(std::lround(K.fx * p.x() / p.z() + K.cx)), v = int(std::lround(K.fy * p.y() / p.z() + K.cy));
    if (u < r || v < r || u >= w - r || v >= h - r || bad[size_t(v) * w + u]) continue;
    const Eigen::Vector3d ray = p / p.z();  // scaled to unit depth
    const Eigen::Vector3d n = T_camera_world.linear() * s.normal.cast<double>();
    const double along = (double(depth.at(u, v)) - p.z()) * ray.norm();
    out.push_back(std::abs(along * n.dot(ray.normalized())));
  }
  std::sort(out.begin(), out.end());
  return out;
}

double sortedQuantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::infinity();
  return sorted[size_t(std::clamp(q, 0.0, 1.0) * double(sorted.size() - 1))];
}

}  // namespace vklabel::eval
