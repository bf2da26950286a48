#pragma once
// Stanford PLY: the one reader and writer behind meshes (core/mesh), scene clouds (core/align) and
// the surfel map (map.ply). Reads ascii, binary_little_endian and binary_big_endian; writes binary
// little-endian. Errors name the file and the line (ascii) or element row.
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace vklabel::io {

// A scalar vertex property that is not one of PlyData's named attributes (a surfel map's
// 'confidence' and 'radius', for example).
struct PlyScalar {
  std::string name;
  std::vector<float> values;  // one per vertex
};

// The vertex element and the faces. Each attribute is empty or has one entry per vertex.
struct PlyData {
  std::vector<Eigen::Vector3f> positions;  // x y z
  std::vector<Eigen::Vector3f> normals;    // nx ny nz
  std::vector<Eigen::Vector3f> colors;     // red green blue (or diffuse_*), integer types scaled to [0, 1]
  std::vector<Eigen::Vector2f> uvs;        // texture_u texture_v (read: also u v, s t, texture_s texture_t)
  std::vector<PlyScalar> scalars;          // every other non-list vertex property, in file order
  std::vector<Eigen::Vector3i> triangles;  // the faces' vertex_indices, polygons split into fans

  // Read: the names of the vertex element's non-list properties, in file order.
  std::vector<std::string> vertex_properties;
  bool hasVertexProperty(std::string_view name) const;
  // The scalar property called `name`; nullptr when there is none.
  const PlyScalar* scalar(std::string_view name) const;
};

// Needs a vertex element with x, y and z. A named attribute is filled when the file has any of its
// components (the others read as 0); other elements are skipped.
PlyData readPly(const std::string& path);

struct PlyWriteOptions {
  std::string comment = "written by vklabel";
  bool face_element = false;  // write `element face` (with PlyData::triangles, possibly none)
};

// Properties in this order, each group only when its attribute is not empty: float x y z,
// float nx ny nz, uchar red green blue (colours clamped to [0, 1] and rounded), float texture_u
// texture_v, one float per scalar; then `element face` with list uchar int vertex_indices when
// options.face_element. Written atomically (writeFileAtomic).
void writePly(const std::string& path, const PlyData& data, const PlyWriteOptions& options = {});

}  // namespace vklabel::io
