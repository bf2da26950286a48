#pragma once
// A triangle mesh in metres, in its object frame. Per-vertex attributes are parallel arrays;
// a mesh loaded from OBJ is "unwelded" where positions share different UVs/normals.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "core/types/image.h"

namespace vklabel {

struct Mesh {
  std::string name;                     // file stem or object name, for messages
  std::vector<Eigen::Vector3f> positions;  // metres
  std::vector<Eigen::Vector3f> normals;    // unit, per vertex (computed when the file has none)
  std::vector<Eigen::Vector2f> uvs;        // texture coordinates (v up, OBJ convention); may be empty
  std::vector<Eigen::Vector3f> colors;     // per-vertex RGB in [0, 1] (PLY); may be empty
  std::vector<Eigen::Vector3i> triangles;  // indices into the arrays above, counter-clockwise
  ImageRgb8 texture;                       // diffuse texture (OBJ map_Kd); may be empty
  Eigen::Vector3f diffuse = Eigen::Vector3f(0.7f, 0.7f, 0.7f);  // colour when no texture/vertex colours

  bool empty() const { return triangles.empty(); }
};

// Axis-aligned bounds and related sizes, metres.
struct MeshBounds {
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
  Eigen::Vector3f extent() const { return max - min; }
};

// A point on a mesh surface with its normal (dense sampling for ICP and crops).
struct SurfacePoint {
  Eigen::Vector3f position;
  Eigen::Vector3f normal;
};

}  // namespace vklabel
