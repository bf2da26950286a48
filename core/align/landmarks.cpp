#include "core/align/landmarks.h"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/eval/umeyama.h"
#include "core/types/error.h"

namespace vklabel::align {

namespace {

void checkSpread(const std::vector<Eigen::Vector3d>& pts, const char* which, const LandmarkOptions& o) {
  for (size_t i = 0; i < pts.size(); ++i) {
    VKL_CHECK(pts[i].allFinite()) << "landmarks: " << which << " point " << i + 1 << " is not finite";
    for (size_t j = 0; j < i; ++j)
      VKL_CHECK((pts[i] - pts[j]).norm() >= o.min_separation_m)
          << "landmarks: " << which << " points " << j + 1 << " and " << i + 1 << " coincide (closer than "
          << o.min_separation_m * 1000 << " mm)";
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  // Eigenvalues ascending: the two smallest are the squared spread off the principal line.
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues();
  const double off_line = std::sqrt(std::max(0.0, ev[0] + ev[1]) / double(pts.size()));
  VKL_CHECK(off_line >= o.min_line_distance_m)
      << "landmarks: the " << which << " points are collinear (RMS " << off_line * 1000
      << " mm from a line); pick points that form a triangle";
}

}  // namespace

LandmarkFit fitLandmarks(const std::vector<Eigen::Vector3d>& scene_points,
                         const std::vector<Eigen::Vector3d>& model_points, const LandmarkOptions& o) {
  VKL_CHECK(scene_points.size() == model_points.size())
      << "landmarks: " << scene_points.size() << " scene points but " << model_points.size() << " model points";
  VKL_CHECK(scene_points.size() >= 3) << "landmarks: need at least 3 point pairs, got " << scene_points.size();
  checkSpread(scene_points, "scene", o);
  checkSpread(model_points, "model", o);
  const eval::Similarity a = eval::alignUmeyama(model_points, scene_points, false);
  LandmarkFit fit;
  fit.T_world_object.linear() = a.R;
  fit.T_world_object.translation() = a.t;
  double sq = 0.0;
  for (size_t i = 0; i < model_points.size(); ++i) sq += (a.apply(model_points[i]) - scene_points[i]).squaredNorm();
  fit.rms_m = std::sqrt(sq / double(model_points.size()));
  return fit;
}

}  // namespace vklabel::align
