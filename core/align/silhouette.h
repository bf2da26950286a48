#pragma once
// An object's silhouette in a window of a camera image, on the CPU: the pixels whose centre (at
// integer coordinates, as the label renderer) a posed mesh covers. The colour fit draws it a few
// thousand times per object, so the mesh is welded and simplified first and only the window is
// drawn.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::align {

// Positions and triangles only, welded (seam copies of an OBJ become one vertex, so the
// simplification cannot open the surface along them).
struct SilhouetteMesh {
  std::vector<Eigen::Vector3f> positions;  // object frame, metres
  std::vector<Eigen::Vector3i> triangles;
};

// `mesh` welded, then simplified to at most max_triangles while the surface moves less than
// max_error_m (a fraction of a pixel at working distances).
SilhouetteMesh makeSilhouetteMesh(const Mesh& mesh, size_t max_triangles = 4000, double max_error_m = 0.0005);

// A window of an image: columns u0..u0+width-1, rows v0..v0+height-1.
struct PixelBox {
  int u0 = 0, v0 = 0, width = 0, height = 0;
  size_t pixels() const { return size_t(width) * size_t(height); }
};

// The unclipped bounding box of the mesh's projection at T_camera_object (pixel coordinates);
// none when a vertex is closer than near_m or the mesh is empty.
struct ProjectedBounds {
  double u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  // The share of the box's area inside the image (0..1).
  double shareInImage(const Intrinsics& K) const;
};
std::optional<ProjectedBounds> projectedBounds(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object,
                                               const Intrinsics& K, double near_m = 0.05);

// The window round the mesh's projection, `margin_px` wider on each side, clipped to the image;
// empty (width 0) when projectedBounds has none or nothing is in the image.
PixelBox projectedBox(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K,
                      int margin_px, double near_m = 0.05);

// What rasterSilhouette keeps between calls on one window, so that a fit drawing thousands of
// outlines neither allocates nor clears per call: a pixel counts when its stamp is not yet the
// call's pass number.
struct SilhouetteBuffers {
  std::vector<uint32_t> stamp;            // per window pixel
  uint32_t pass = 0;
  std::vector<Eigen::Vector3f> projected;  // per vertex: window coordinates and camera depth
  std::vector<uint32_t> covered;           // the last call's result
};

// The pixels of `box` the mesh covers at T_camera_object, each once, as indices within the window
// (row * box.width + column), in no particular order; the returned vector is buffers.covered.
// Use one SilhouetteBuffers per window. Triangles with a vertex closer than near_m are skipped
// (projectedBox refuses such poses).
const std::vector<uint32_t>& rasterSilhouette(const SilhouetteMesh& mesh, const Eigen::Isometry3f& T_camera_object,
                                              const Intrinsics& K, const PixelBox& box, SilhouetteBuffers& buffers,
                                              float near_m = 0.05f);

}  // namespace vklabel::align
