#pragma once
// The fixed transform between two frames of one object: a mesh in its own frame and a point set
// sampled from the same object's surface in another frame (e.g. the YCB google_16k mesh and the
// YCB-Video model points). Both cover the whole surface, so the search starts from centroid
// alignment and tries a set of rotations, each refined by ICP; the best-fitting one wins.
#include <Eigen/Geometry>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::align {

struct MeshToPointsOptions {
  int extra_rotations = 48;    // uniformRotations(n), tried after the 24 axis-aligned rotations
  size_t search_points = 500;  // points used during the search
  double inlier_distance_m = 0.003;
  double sample_spacing_m = 0.002;
};

struct MeshToPointsFit {
  Eigen::Isometry3d T_points_mesh = Eigen::Isometry3d::Identity();  // mesh frame -> point-set frame
  double rmse_m = 0.0;                                              // point-to-plane RMS of the inlier points
  double inlier_fraction = 0.0;  // points within inlier_distance_m of the mesh surface
};

// Throws when points has fewer than 10 entries.
MeshToPointsFit alignMeshToPoints(const Mesh& mesh, const std::vector<Eigen::Vector3d>& points,
                                  const MeshToPointsOptions& options = {});

}  // namespace vklabel::align
