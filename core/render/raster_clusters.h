#pragma once
// Triangles of the compute label rasteriser (label_raster.comp): packed for two texel fetches
// each, in clusters of one workgroup whose bounds let the host skip, per frame, the clusters
// that cannot show a pixel. On lavapipe a workgroup costs the same whatever its lanes do (both
// sides of every branch run under masks), so what is skipped must be skipped before dispatch.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::render::detail {

// Coordinates are 21-bit steps of (hi - lo) / kPackedMax from lo, the mesh's bounds: 1/2M of its
// extent (0.5 um for a 1 m object); shared vertices stay shared, so meshes stay watertight.
constexpr uint32_t kPackedMax = (1u << 21) - 1;
constexpr uint32_t kClusterTriangles = 64;  // label_raster.comp's workgroup size

struct Cluster {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // bounding sphere of its vertices, object frame
  double radius = 0.0;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // normal cone: every (counter-clockwise) unit
  double spread = 3.2;                               // normal within `spread` radians of axis
  double cos_spread = -1.0, sin_spread = 0.0;
};

struct PackedMesh {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  // 8 words per triangle: bit 21 k of a triangle's bits starts coordinate k % 3 of vertex k / 3.
  // Triangles are ordered by normal direction, then position, so a cluster's cone is narrow.
  std::vector<uint32_t> words;
  std::vector<Cluster> clusters;  // triangles [64 c, 64 c + 64) (the last may be shorter)
};

PackedMesh packMesh(const Mesh& mesh);

// Hidden only when no triangle of the cluster can cover a pixel centre: its sphere lies outside
// the view frustum of K (pixel centres 0..width-1 and their half-pixel borders) or behind near_m,
// or (back_faces_hidden) every triangle faces away from the camera. Otherwise InFront when the
// sphere is wholly in front of the near plane (no triangle needs clipping), else CutByNear.
enum class ClusterView { Hidden, InFront, CutByNear };
ClusterView clusterView(const Cluster& c, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K, double near_m,
                        bool back_faces_hidden);

}  // namespace vklabel::render::detail
