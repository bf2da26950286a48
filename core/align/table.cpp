#include "core/align/table.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "core/types/error.h"

namespace vklabel::align {

namespace {

// Least-squares plane through points: normal = eigenvector of the smallest covariance eigenvalue.
bool fitPlane(const std::vector<Eigen::Vector3d>& pts, Eigen::Vector3d& normal, double& offset) {
  if (pts.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  normal = es.eigenvectors().col(0);
  offset = normal.dot(mean);
  return true;
}

}  // namespace

TablePlane fitTablePlane(const SceneCloud& cloud, const Eigen::Vector3d& click, const TableOptions& o) {
  std::vector<Eigen::Vector3d> region;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();  // of the region's points, for orientation
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.positions[i].cast<double>();
    if ((p - click).norm() > o.seed_radius_m) continue;
    region.push_back(p);
    normal_sum += cloud.normals[i].cast<double>();
  }
  VKL_CHECK(region.size() >= 10) << "table: only " << region.size() << " scene points within " << o.seed_radius_m
                                 << " m of the click (" << click.transpose() << "); click on the table";

  // RANSAC: the plane through three random points with the most inliers, among planes passing
  // within the inlier threshold of the click (the user clicked the table, not a box top beside it).
  std::mt19937 rng(o.seed);
  std::uniform_int_distribution<size_t> pick(0, region.size() - 1);
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  double best_d = 0.0;
  size_t best_count = 0;
  for (int it = 0; it < o.iterations; ++it) {
    const Eigen::Vector3d &a = region[pick(rng)], &b = region[pick(rng)], &c = region[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    const double d = n.dot(a);
    if (std::abs(n.dot(click) - d) > o.inlier_threshold_m) continue;
    size_t count = 0;
    for (const auto& p : region) count += std::abs(n.dot(p) - d) <= o.inlier_threshold_m;
    if (count > best_count) best_count = count, best_n = n, best_d = d;
  }
  VKL_CHECK(best_count >= 10) << "table: no plane passes within " << o.inlier_threshold_m << " m of the click ("
                              << click.transpose() << ")";

  // Least squares on the inliers, then on a tightening band around the plane.
  double threshold = o.inlier_threshold_m, rms = 0.0;
  std::vector<Eigen::Vector3d> in;
  for (int round = 0; round <= o.refine_rounds; ++round) {
    in.clear();
    for (const auto& p : region)
      if (std::abs(best_n.dot(p) - best_d) <= threshold) in.push_back(p);
    Eigen::Vector3d n;
    double d;
    if (!fitPlane(in, n, d)) break;
    if (n.dot(best_n) < 0) n = -n, d = -d;
    best_n = n, best_d = d;
    double sq = 0.0;
    std::vector<double> abs_res;
    abs_res.reserve(in.size());
    for (const auto& p : in) {
      sq += (n.dot(p) - d) * (n.dot(p) - d);
      abs_res.push_back(std::abs(n.dot(p) - d));
    }
    rms = std::sqrt(sq / double(in.size()));
    // The median absolute residual of the band ignores what lies in it off the plane, as long as
    // the plane holds most of the band's points.
    std::nth_element(abs_res.begin(), abs_res.begin() + long(abs_res.size() / 2), abs_res.end());
    threshold = std::max(o.min_refine_threshold_m, o.refine_sigmas * 1.4826 * abs_res[abs_res.size() / 2]);
  }

  // Towards the cameras: most viewpoints on the positive side (or the points' normals, which face
  // the cameras that measured them).
  double votes = 0;
  for (const Eigen::Vector3d& v : cloud.viewpoints) votes += best_n.dot(v) - best_d > 0 ? 1 : -1;
  if (cloud.viewpoints.empty()) votes = best_n.dot(normal_sum);
  if (votes < 0) best_n = -best_n, best_d = -best_d;

  TablePlane t;
  t.normal = best_n;
  t.offset = best_d;
  t.region = region.size();
  t.rms_m = rms;
  for (const auto& p : region) t.inliers += std::abs(best_n.dot(p) - best_d) <= o.inlier_threshold_m;
  Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  if (std::abs(x.dot(best_n)) > 0.9) x = Eigen::Vector3d::UnitY();
  x = (x - x.dot(best_n) * best_n).normalized();
  t.T_world_table.linear().col(0) = x;
  t.T_world_table.linear().col(1) = best_n.cross(x);
  t.T_world_table.linear().col(2) = best_n;
  t.T_world_table.translation() = click - t.distance(click) * best_n;
  return t;
}

TableVerdict checkTablePlane(const TablePlane& table, const std::vector<Eigen::Isometry3d>& T_world_cameras,
                             const TableChecks& c) {
  VKL_CHECK(!T_world_cameras.empty()) << "table: no camera poses to check the plane against";
  TableVerdict v;
  v.inlier_fraction = table.region ? double(table.inliers) / double(table.region) : 0.0;
  std::vector<double> tilts;
  for (const Eigen::Isometry3d& T : T_world_cameras) {
    const Eigen::Vector3d up = -T.linear().col(1);
    tilts.push_back(std::acos(std::clamp(up.dot(table.normal), -1.0, 1.0)) * 180.0 / M_PI);
  }
  std::nth_element(tilts.begin(), tilts.begin() + long(tilts.size() / 2), tilts.end());
  v.tilt_deg = tilts[tilts.size() / 2];
  std::ostringstream why;
  if (v.inlier_fraction < c.min_inlier_fraction)
    why << "only " << std::lround(100 * v.inlier_fraction) << " % of the points near the click lie on the plane (at least "
        << std::lround(100 * c.min_inlier_fraction) << " % expected): click open table, away from objects and edges";
  if (v.tilt_deg > c.max_tilt_deg)
    why << (why.tellp() > 0 ? "; " : "") << "the plane's normal is " << std::lround(v.tilt_deg)
        << " degrees from the cameras' up direction (at most " << std::lround(c.max_tilt_deg)
        << "): it faces the camera like a wall, not up like a table";
  v.reason = why.str();
  v.passed = v.reason.empty();
  return v;
}

std::vector<uint32_t> aboveTable(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T_world_table,
                                 double min_height_m, double max_height_m) {
  const Eigen::Vector3f n = T_world_table.linear().col(2).cast<float>();
  const float h0 = float(n.cast<double>().dot(T_world_table.translation()));
  std::vector<uint32_t> out;
  for (size_t i = 0; i < points.size(); ++i) {
    const float h = n.dot(points[i]) - h0;
    if (h >= min_height_m && h <= max_height_m) out.push_back(uint32_t(i));
  }
  return out;
}

}  // namespace vklabel::align
