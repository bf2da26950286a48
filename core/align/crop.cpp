#include "core/align/crop.h"

#include <algorithm>

#include "core/align/detail/helpers.h"
#include "core/align/point_index.h"
#include "core/types/error.h"

namespace vklabel::align {

std::vector<uint32_t> cropNearModel(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                                    const Eigen::Isometry3d& T_world_object, const CropOptions& o) {
  VKL_CHECK(o.distance_m > 0) << "crop: the distance must be positive, got " << o.distance_m << " m";
  const Eigen::Isometry3f T_ow = T_world_object.inverse().cast<float>();
  const Eigen::Vector3f c = model.centroid.cast<float>();
  const float d = float(o.distance_m), reach2 = float((model.radius + o.distance_m) * (model.radius + o.distance_m));
  std::vector<uint8_t> keep(points.size(), 0);
  const int workers = detail::workerCount(0, points.size(), 20000);
  detail::parallelChunks(points.size(), workers, [&](size_t b, size_t e, int) {
    for (size_t i = b; i < e; ++i) {
      const Eigen::Vector3f q = T_ow * points[i];
      if ((q - c).squaredNorm() > reach2) continue;  // outside the bounding sphere: cheap reject
      keep[i] = model.index.nearest(q, d) >= 0;
    }
  });
  std::vector<uint32_t> out;
  for (size_t i = 0; i < points.size(); ++i)
    if (keep[i]) out.push_back(uint32_t(i));
  return o.largest_cluster ? largestCluster(points, out, o.cluster_radius_m) : out;
}

std::vector<uint32_t> largestCluster(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& indices,
                                     double radius_m) {
  if (indices.empty()) return {};
  std::vector<Eigen::Vector3f> sub;
  sub.reserve(indices.size());
  for (uint32_t i : indices) sub.push_back(points[i]);
  const PointIndex index(std::move(sub));
  std::vector<int> label(indices.size(), -1);
  std::vector<uint32_t> stack, nb;
  int best = -1;
  size_t best_size = 0;
  for (size_t seed = 0; seed < indices.size(); ++seed) {
    if (label[seed] >= 0) continue;
    const int id = int(seed);
    size_t size = 0;
    stack.assign(1, uint32_t(seed));
    label[seed] = id;
    while (!stack.empty()) {
      const uint32_t k = stack.back();
      stack.pop_back();
      ++size;
      index.withinRadius(index.points()[k], float(radius_m), &nb);
      for (uint32_t j : nb)
        if (label[j] < 0) label[j] = id, stack.push_back(j);
    }
    if (size > best_size) best_size = size, best = id;
  }
  std::vector<uint32_t> out;
  out.reserve(best_size);
  for (size_t k = 0; k < indices.size(); ++k)
    if (label[k] == best) out.push_back(indices[k]);
  return out;
}

}  // namespace vklabel::align
