#include "core/eval/pose_errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <numbers>

#include "core/eval/trajectory_metrics.h"
#include "core/types/error.h"

namespace vklabel::eval {

namespace {

std::vector<Eigen::Vector3d> transformed(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out(points.size());
  for (size_t i = 0; i < points.size(); ++i) out[i] = T * points[i];
  return out;
}

void checkPoints(const std::vector<Eigen::Vector3d>& points, const char* what) {
  VKL_CHECK(!points.empty()) << what << ": the model has no points";
}

struct Cloud {
  const std::vector<Eigen::Vector3d>* points;
  size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][int(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, uint32_t>;

// Distance from the camera centre to the surface point a depth pixel sees (bop_toolkit's
// depth_im_to_dist_im, in double as it computes them), 0 where there is no depth.
std::vector<double> distanceImage(const ImageF32& depth, const Intrinsics& K) {
  std::vector<double> d(depth.pixels());
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) {
      const double z = depth.at(u, v);
      const double x = (u - K.cx) / K.fx * z, y = (v - K.cy) / K.fy * z;
      d[size_t(v) * depth.width + u] = std::sqrt(x * x + y * y + z * z);
    }
  return d;
}

// BOP19 visibility: the model is visible where it is not behind the test surface by more than
// delta, or where the test has no depth.
bool visible(double d_test, double d_model, double delta) {
  return d_model > 0 && (d_model - d_test <= delta || d_test == 0);
}

}  // namespace

std::vector<Eigen::Isometry3d> symmetryTransforms(const ObjectSymmetries& symmetries, double max_sym_disc_step) {
  VKL_CHECK(max_sym_disc_step > 0 && max_sym_disc_step <= 1)
      << "symmetry discretisation step " << max_sym_disc_step << " must be in (0, 1]";
  std::vector<Eigen::Isometry3d> discrete{Eigen::Isometry3d::Identity()};
  discrete.insert(discrete.end(), symmetries.discrete.begin(), symmetries.discrete.end());
  std::vector<Eigen::Isometry3d> continuous;
  for (const ContinuousSymmetry& c : symmetries.continuous) {
    VKL_CHECK(c.axis.norm() > 0) << "a continuous symmetry has a zero axis";
    const int steps = int(std::ceil(std::numbers::pi / max_sym_disc_step));
    const double step = 2.0 * std::numbers::pi / steps;
    for (int i = 0; i < steps; ++i) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(i * step, c.axis.normalized()).toRotationMatrix();
      T.translation() = -T.linear() * c.offset + c.offset;
      continuous.push_back(T);
    }
  }
  if (continuous.empty()) return discrete;
  std::vector<Eigen::Isometry3d> all;
  all.reserve(discrete.size() * continuous.size());
  for (const Eigen::Isometry3d& d : discrete)
    for (const Eigen::Isometry3d& c : continuous) all.push_back(c * d);
  return all;
}

double add(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points) {
  checkPoints(points, "ADD");
  double sum = 0;
  for (const Eigen::Vector3d& p : points) sum += (T_est * p - T_gt * p).norm();
  return sum / double(points.size());
}

double addS(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points) {
  checkPoints(points, "ADD-S");
  const std::vector<Eigen::Vector3d> est = transformed(T_est, points);
  const Cloud cloud{&est};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  double sum = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = T_gt * p;
    uint32_t index = 0;
    double d2 = 0;
    tree.knnSearch(q.data(), 1, &index, &d2);
    sum += std::sqrt(d2);
  }
  return sum / double(points.size());
}

double mssd(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const std::vector<Eigen::Vector3d>& points,
            const std::vector<Eigen::Isometry3d>& symmetries) {
  checkPoints(points, "MSSD");
  VKL_CHECK(!symmetries.empty()) << "MSSD: no symmetry transforms (the identity at least)";
  const std::vector<Eigen::Vector3d> est = transformed(T_est, points);
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& S : symmetries) {
    const Eigen::Isometry3d T_gt_sym = T_gt * S;
    double worst = 0;
    for (size_t i = 0; i < points.size(); ++i) worst = std::max(worst, (est[i] - T_gt_sym * points[i]).norm());
    best = std::min(best, worst);
  }
  return best;
}

double mspd(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt, const Intrinsics& K,
            const std::vector<Eigen::Vector3d>& points, const std::vector<Eigen::Isometry3d>& symmetries) {
  checkPoints(points, "MSPD");
  VKL_CHECK(!symmetries.empty()) << "MSPD: no symmetry transforms (the identity at least)";
  const auto project = [&K](const Eigen::Vector3d& x) {
    return Eigen::Vector2d(K.fx * x.x() / x.z() + K.cx, K.fy * x.y() / x.z() + K.cy);
  };
  std::vector<Eigen::Vector2d> est(points.size());
  for (size_t i = 0; i < points.size(); ++i) est[i] = project(T_est * points[i]);
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Isometry3d& S : symmetries) {
    const Eigen::Isometry3d T_gt_sym = T_gt * S;
    double worst = 0;
    for (size_t i = 0; i < points.size(); ++i) worst = std::max(worst, (est[i] - project(T_gt_sym * points[i])).norm());
    best = std::min(best, worst);
  }
  return best;
}

double rotationErrorDeg(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) {
  return rotationAngle(T_est.linear() * T_gt.linear().transpose()) * 180.0 / std::numbers::pi;
}

double translationError(const Eigen::Isometry3d& T_est, const Eigen::Isometry3d& T_gt) {
  return (T_est.translation() - T_gt.translation()).norm();
}

std::vector<double> vsd(const ImageF32& depth_est, const ImageF32& depth_gt, const ImageF32& depth_test,
                        const Intrinsics& K, const VsdOptions& options) {
  VKL_CHECK(depth_est.width == depth_test.width && depth_est.height == depth_test.height &&
            depth_gt.width == depth_test.width && depth_gt.height == depth_test.height)
      << "VSD: the depth images differ in size (estimate " << depth_est.width << "x" << depth_est.height << ", truth "
      << depth_gt.width << "x" << depth_gt.height << ", test " << depth_test.width << "x" << depth_test.height << ")";
  VKL_CHECK(!options.taus.empty()) << "VSD: no misalignment tolerance (tau) given";
  VKL_CHECK(!options.normalized_by_diameter || options.diameter > 0)
      << "VSD: normalised by the diameter, but the diameter is " << options.diameter;
  const std::vector<double> dist_test = distanceImage(depth_test, K);
  const std::vector<double> dist_gt = distanceImage(depth_gt, K);
  const std::vector<double> dist_est = distanceImage(depth_est, K);
  std::vector<double> dists;  // over the intersection of the two visible masks
  size_t union_count = 0;
  for (size_t i = 0; i < dist_test.size(); ++i) {
    const bool visib_gt = visible(dist_test[i], dist_gt[i], options.delta);
    // The estimate also counts as visible wherever the truth is and it has a surface
    // (Hodan et al., ECCVW 2016, eq. 14).
    const bool visib_est =
        visible(dist_test[i], dist_est[i], options.delta) || (visib_gt && dist_est[i] > 0);
    if (!visib_gt && !visib_est) continue;
    ++union_count;
    if (visib_gt && visib_est) {
      double d = std::abs(dist_gt[i] - dist_est[i]);
      if (options.normalized_by_diameter) d /= options.diameter;
      dists.push_back(d);
    }
  }
  std::vector<double> errors;
  for (double tau : options.taus) {
    if (union_count == 0) {
      errors.push_back(1.0);
      continue;
    }
    double cost = double(union_count - dists.size());
    for (double d : dists)
      cost += options.cost == VsdOptions::Cost::Step ? (d >= tau ? 1.0 : 0.0) : std::min(1.0, d / tau);
    errors.push_back(cost / double(union_count));
  }
  return errors;
}

}  // namespace vklabel::eval
