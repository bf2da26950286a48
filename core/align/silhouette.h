#pragma once
// An object's silhouette in a window of a camera image, on the CPU: the pixels whose centre (at
// integer coordinates, as the label renderer) a posed mesh covers. The colour fit draws it a few
// thousand times per object, so the mesh is welded and simplified first and only the window is
// drawn.
#include <Eigen/Geometry>
#include <cstdint>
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

// The window round the mesh's projection at T_camera_object, `margin_px` wider on each side,
// clipped to the image; empty (width 0) when a vertex is closer than near_m or nothing is in the
// image.
PixelBox projectedBox(const SilhouetteMesh& mesh, const Eigen::Isometry3d& T_camera_object, const Intrinsics& K,
                      int margin_px, double near_m = 0.05);

// The pixels of `box` the mesh covers at T_camera_object, each once, as indices within the window
// (row * box.width + column), into `covered` (cleared first; in no particular order). `stamp`
// holds box.pixels() entries kept between calls (new ones start at 0) and `pass` (>= 1) must differ
// from every earlier call's on that buffer: a pixel counts when its stamp is not yet `pass`, so
// nothing is cleared per call. Triangles with a vertex closer than near_m are skipped (projectedBox refuses such poses).
void rasterSilhouette(const SilhouetteMesh& mesh, const Eigen::Isometry3f& T_camera_object, const Intrinsics& K,
                      const PixelBox& box, std::vector<uint32_t>& stamp, uint32_t pass,
                      std::vector<uint32_t>& covered, float near_m = 0.05f);

}  // namespace vklabel::align
