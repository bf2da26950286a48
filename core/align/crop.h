#pragma once
// The scene points an object should explain: those near its roughly placed surface.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/align/model.h"

namespace vklabel::align {

struct CropOptions {
  double distance_m = 0.01;        // LabelFusion's 1 cm
  bool largest_cluster = false;    // keep only the largest connected part of the crop
  double cluster_radius_m = 0.01;  // points closer than this are connected
};

// Indices of the points within distance_m of the model surface posed by T_world_object. The
// surface is the dense sample set, not the mesh vertices (a vertex crop starves large flat faces
// whose few vertices sit at the corners).
std::vector<uint32_t> cropNearModel(const std::vector<Eigen::Vector3f>& points, const ModelCloud& model,
                                    const Eigen::Isometry3d& T_world_object, const CropOptions& options = {});

// The largest set of `indices` connected by steps shorter than radius_m (Euclidean clustering,
// Rusu 2009, sec. 6.2), in ascending index order.
std::vector<uint32_t> largestCluster(const std::vector<Eigen::Vector3f>& points, const std::vector<uint32_t>& indices,
                                     double radius_m);

}  // namespace vklabel::align
