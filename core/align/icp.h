#pragma once
// Rigid refinement of a model pose against scene points: point-to-plane ICP (Chen & Medioni 1992)
// with the choices Rusinkiewicz & Levoy (3DIM 2001) found fast and robust: random sampling of the
// scene points, closest-point matching in a KD-tree, distance-based rejection, point-to-plane
// error minimised by linearised least squares. Residuals are weighted by an M-estimator (IRLS,
// Huber 1964 / Tukey biweight; see Babin et al., ICRA 2019) and correspondence distances shrink
// coarse to fine. Scene points are matched to dense model samples, whose normals are exact
// triangle normals, so scene normals are not needed.
#include <Eigen/Geometry>
#include <vector>

#include "core/align/model.h"

namespace vklabel::align {

enum class RobustKernel { None, Huber, Tukey };

struct IcpOptions {
  // Correspondence distance of each level, coarse to fine (metres).
  std::vector<double> max_distances_m{0.03, 0.015, 0.005};
  int max_iterations = 20;   // per level
  size_t max_points = 3000;  // scene points sampled (at random, once per level); 0 = all
  RobustKernel kernel = RobustKernel::Tukey;
  double kernel_fraction = 1.0;  // Tukey c (or Huber k) = this x the level's distance
  // A level stops when one step rotates less than this and moves less than that.
  double converged_rotation_rad = 1e-4;   // 0.006 degrees
  double converged_translation_m = 1e-5;  // 0.01 mm
  // Coloured ICP (Park et al., ICCV 2017) on the finest level, where scene colours are given and
  // the model has them: each matched point adds the luminance residual against the model's linear
  // colour model at its match, times this weight (metres per unit of luminance), with the gain and
  // offset between model and scene luminance fitted each iteration. It pins what the shape leaves
  // free (a box face slides along itself) by the texture's edges. 0 = geometry only.
  double color_weight_m = 0.005;
  uint32_t seed = 1;
  int threads = 0;  // 0 = all cores (a second one from 2000 sampled points up)
};

struct IcpResult {
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  int iterations = 0;          // over all levels
  bool converged = false;      // the finest level met the step criteria before max_iterations
  size_t correspondences = 0;  // at the last iteration
  double rmse_m = 0.0;         // point-to-plane RMS of those correspondences
};

// Refines T_world_object (model frame -> world) so the scene points lie on the model surface.
// Throws when there are fewer than 6 points.
IcpResult icp(const std::vector<Eigen::Vector3f>& scene_points, const ModelCloud& model,
              const Eigen::Isometry3d& T_world_object, const IcpOptions& options = {});
// The same with the scene points' colours (RGB in [0, 1], one per point; empty = none) for the
// colour term (IcpOptions::color_weight_m).
IcpResult icp(const std::vector<Eigen::Vector3f>& scene_points, const std::vector<Eigen::Vector3f>& scene_colors,
              const ModelCloud& model, const Eigen::Isometry3d& T_world_object, const IcpOptions& options = {});

}  // namespace vklabel::align
