#pragma once
// The rough pose from clicked landmarks: >= 3 scene points and the same points on the model, fitted
// by least squares (Umeyama 1991, via core/eval's implementation).
#include <Eigen/Geometry>
#include <vector>

namespace vklabel::align {

struct LandmarkOptions {
  double min_separation_m = 0.002;     // two clicks closer than this are the same point
  double min_line_distance_m = 0.002;  // RMS distance from the best-fit line below this = collinear
};

struct LandmarkFit {
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();  // model points -> scene points
  double rms_m = 0.0;                                                // residual of the landmarks after the fit
};

// Throws a one-line vklabel::Error for mismatched counts, fewer than 3 pairs, coincident or
// collinear points (either set): a rotation about the line through them would be unconstrained.
LandmarkFit fitLandmarks(const std::vector<Eigen::Vector3d>& scene_points,
                         const std::vector<Eigen::Vector3d>& model_points, const LandmarkOptions& options = {});

}  // namespace vklabel::align
