#include "core/align/mesh_to_points.h"

#include "core/align/detail/helpers.h"
#include "core/align/icp.h"
#include "core/align/model.h"
#include "core/align/quality.h"
#include "core/align/rotations.h"
#include "core/types/error.h"

namespace vklabel::align {

MeshToPointsFit alignMeshToPoints(const Mesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                  const MeshToPointsOptions& o) {
  VKL_CHECK(points.size() >= 10) << "mesh '" << mesh.name << "': need at least 10 points to align to, got "
                                 << points.size();
  const ModelCloud model = makeModelCloud(mesh, o.sample_spacing_m);
  std::vector<Eigen::Vector3f> all;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) all.push_back(p.cast<float>()), centroid += p;
  centroid /= double(points.size());
  std::vector<Eigen::Vector3f> subset;
  for (uint32_t i : detail::randomSubset(all.size(), o.search_points, 3)) subset.push_back(all[i]);

  std::vector<Eigen::Matrix3d> rotations = axisRotations();
  for (const Eigen::Matrix3d& R : uniformRotations(o.extra_rotations)) rotations.push_back(R);
  // The points play the scene: ICP moves them onto the mesh samples. T maps mesh -> points.
  const IcpOptions search{.max_distances_m = {0.03, 0.01, 0.005}, .max_iterations = 10, .max_points = 0, .threads = 1};
  std::vector<std::pair<double, Eigen::Isometry3d>> result(rotations.size());
  detail::parallelChunks(rotations.size(), detail::workerCount(0, rotations.size(), 8), [&](size_t b, size_t e, int) {
    for (size_t k = b; k < e; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = rotations[k];
      T.translation() = centroid - rotations[k] * model.centroid;
      const IcpResult r = icp(subset, model, T, search);
      const Residuals f = residuals(subset, model, r.T_world_object, o.inlier_distance_m, 1);
      result[k] = {double(f.inliers) / double(f.points) - 1e-3 * f.rmse_m / o.inlier_distance_m, r.T_world_object};
    }
  });
  const auto best =
      std::max_element(result.begin(), result.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const IcpOptions fine{.max_distances_m = {0.01, 0.005, 0.003}, .max_iterations = 30, .max_points = 0};
  const IcpResult r = icp(all, model, best->second, fine);
  const Residuals f = residuals(all, model, r.T_world_object, o.inlier_distance_m);
  MeshToPointsFit fit;
  fit.T_points_mesh = r.T_world_object;
  fit.rmse_m = f.rmse_m;
  fit.inlier_fraction = double(f.inliers) / double(f.points);
  return fit;
}

}  // namespace vklabel::align
