#pragma once
// Accuracy of a reconstructed mesh against the true surface (`vklabel bench mesh`, docs/meshing.md).
// The true surface is what the camera saw: exact depth images (vklabel synth writes one per
// frame, gt/NNNNNN-depth.png) at the true poses, each triangulated over its pixel grid. That
// covers the room and the table as well as the objects, and "seen" needs no visibility test.
#include <Eigen/Geometry>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::eval {

struct TrueSurfaceOptions {
  int pixel_stride = 2;       // every n-th pixel along rows and columns
  double min_depth_m = 0.1;   // as the reconstruction integrates
  double max_depth_m = 3.0;
  double edge_jump_m = 0.02;  // grid cells with a larger depth step are left out (occlusion edges)
};

// Adds one exact depth image (metres, 0 = none) seen from T_world_camera to `surface`
// (world frame): its pixels as vertices, each grid cell as two triangles.
void addDepthSurface(Mesh& surface, const ImageF32& depth, const Intrinsics& K, const Eigen::Isometry3d& T_world_camera,
                     const TrueSurfaceOptions& options = {});

struct MeshAccuracy {
  double mean_m = 0, p95_m = 0;  // mesh vertices -> true surface (accuracy)
  double completeness = 0;       // fraction of true-surface vertices within `within_m` of the mesh
  double within_m = 0.005;
  size_t mesh_vertices = 0, true_vertices = 0;
};

// Point-to-triangle distances both ways: each mesh vertex to the nearest true triangle, and
// each true vertex to the nearest mesh triangle (looked for among the triangles of its 8 nearest
// vertices). Throws when either mesh has no triangles.
MeshAccuracy meshAccuracy(const Mesh& mesh, const Mesh& truth, double within_m = 0.005);

}  // namespace vklabel::eval
