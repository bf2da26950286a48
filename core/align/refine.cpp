#include "core/align/refine.h"

#include <cmath>

#include "core/types/error.h"

namespace vklabel::align {

namespace {

std::vector<Eigen::Vector3f> gather(const std::vector<Eigen::Vector3f>& pts, const std::vector<uint32_t>& idx) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(idx.size());
  for (uint32_t i : idx) out.push_back(pts[i]);
  return out;
}

}  // namespace

PoseFit refinePose(const AlignTarget& target, const ModelCloud& model, const Eigen::Isometry3d& T_rough,
                   const RefineOptions& o, const SceneVisibility* visibility) {
  PoseFit fit;
  fit.T_world_object = T_rough;
  std::vector<Eigen::Vector3f> crop, crop_colors;
  for (int round = 0; round < std::max(1, o.max_rounds); ++round) {
    const std::vector<uint32_t> idx = cropNearModel(target.points, model, fit.T_world_object, o.crop);
    crop = gather(target.points, idx);
    crop_colors = target.colors.empty() ? std::vector<Eigen::Vector3f>{} : gather(target.colors, idx);
    VKL_CHECK(crop.size() >= 6) << "align: only " << crop.size() << " scene points within " << o.crop.distance_m * 1000
                                << " mm of the placed '" << model.name
                                << "': the rough pose is too far off, or the object is not in the scene cloud";
    IcpOptions icp_options = o.icp;
    if (round > 0 && !icp_options.max_distances_m.empty())
      icp_options.max_distances_m.assign(1, icp_options.max_distances_m.back());
    const IcpResult r = icp(crop, crop_colors, model, fit.T_world_object, icp_options);
    const Eigen::Isometry3d delta = fit.T_world_object.inverse() * r.T_world_object;
    fit.T_world_object = r.T_world_object;
    fit.icp_iterations += r.iterations;
    fit.rounds = round + 1;
    if (delta.translation().norm() < 5e-4 && Eigen::AngleAxisd(delta.linear()).angle() < 4e-3) break;
  }
  const PoseFit judged = evaluatePose(target, model, fit.T_world_object, o, visibility);
  fit.cropped = judged.cropped;
  fit.quality = judged.quality;
  return fit;
}

PoseFit evaluatePose(const AlignTarget& target, const ModelCloud& model, const Eigen::Isometry3d& T_world_object,
                     const RefineOptions& o, const SceneVisibility* visibility) {
  PoseFit fit;
  fit.T_world_object = T_world_object;
  const std::vector<Eigen::Vector3f> crop =
      gather(target.points, cropNearModel(target.points, model, T_world_object, o.crop));
  fit.cropped = crop.size();
  fit.quality = visibility ? evaluateFit(crop, model, T_world_object, *visibility, o.quality)
                           : evaluateFit(crop, model, T_world_object, target, o.quality);
  return fit;
}

PoseFit alignThreePoint(const AlignTarget& target, const ModelCloud& model,
                        const std::vector<Eigen::Vector3d>& scene_points,
                        const std::vector<Eigen::Vector3d>& model_points, const RefineOptions& options,
                        double* landmark_rms_m) {
  const LandmarkFit rough = fitLandmarks(scene_points, model_points);
  if (landmark_rms_m) *landmark_rms_m = rough.rms_m;
  return refinePose(target, model, rough.T_world_object, options);
}

}  // namespace vklabel::align
