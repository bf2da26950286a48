#pragma once
// The support plane from one click (LabelFusion's table step): RANSAC (Fischler & Bolles 1981)
// over the points near the click, least-squares refinement on the inliers, the normal oriented
// towards the cameras, and a table-up frame for the scene.
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "core/align/cloud.h"

namespace vklabel::align {

struct TableOptions {
  double seed_radius_m = 0.3;        // RANSAC uses the points this close to the click (LabelFusion)
  double inlier_threshold_m = 0.02;  // RANSAC inlier distance (LabelFusion)
  int iterations = 300;
  // After the least-squares fit on the 2 cm inliers, the fit is repeated on points within
  // refine_sigmas robust standard deviations (1.4826 x the band's median absolute residual; at least
  // min_refine_threshold_m): the 2 cm band includes the bottoms of objects standing on the table
  // and things lying on it (a keyboard), which would tilt and lift the plane.
  double refine_sigmas = 3.0;
  double min_refine_threshold_m = 0.003;
  int refine_rounds = 3;
  uint32_t seed = 1;
};

struct TablePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, world, pointing towards the cameras
  double offset = 0.0;                                // normal . x = offset on the plane
  // Table-up frame: z = normal, origin = the click projected onto the plane, x = world x (or y
  // when that is near the normal) projected onto the plane.
  Eigen::Isometry3d T_world_table = Eigen::Isometry3d::Identity();
  size_t inliers = 0;  // within inlier_threshold_m of the final plane, in the seed region
  size_t region = 0;   // points in the seed region
  double rms_m = 0.0;  // of the final refinement's points
  double distance(const Eigen::Vector3d& x) const { return normal.dot(x) - offset; }
};

// The normal is oriented towards the majority of the cloud's viewpoints, or, without viewpoints,
// to agree with the normals of the inlier points (which face the cameras). Throws when fewer than
// 10 points are near the click or no plane passes near it.
TablePlane fitTablePlane(const SceneCloud& cloud, const Eigen::Vector3d& click, const TableOptions& options = {});

// What a table fit must satisfy to be stored (docs/alignment.md has the measurements behind the
// thresholds).
struct TableChecks {
  // Of the seed region's points, the share within the inlier threshold of the plane: a table top
  // holds most of the region even with objects on it; a plane through clutter or a corner does not.
  double min_inlier_fraction = 0.5;
  // The plane must be seen from above: the angle between its normal and the cameras' up direction
  // (minus the image's v axis) at most this. A wall or cabinet front facing a camera that looks
  // ahead or down is at 90 degrees or more; a table under a camera pitched down by p degrees is at p.
  double max_tilt_deg = 60.0;
};

struct TableVerdict {
  bool passed = false;
  std::string reason;            // why it failed (empty when passed)
  double inlier_fraction = 0.0;  // inliers / region
  double tilt_deg = 0.0;         // median over the cameras of the angle between normal and camera up
};

// T_world_cameras: the views the scene was recorded from (the trajectory; identity for a scene of
// one frame), at least one.
TableVerdict checkTablePlane(const TablePlane& table, const std::vector<Eigen::Isometry3d>& T_world_cameras,
                             const TableChecks& checks = {});

// Indices of the points between min_height_m and max_height_m above the table (table-frame z).
std::vector<uint32_t> aboveTable(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T_world_table,
                                 double min_height_m = 0.005, double max_height_m = 1.0);

}  // namespace vklabel::align
