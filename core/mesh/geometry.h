#pragma once
// Sizes and normals of a mesh, metres.
#include <optional>
#include <string>

#include "core/types/mesh.h"

namespace vklabel::mesh {

// Axis-aligned bounds of the vertex positions (all zero for a mesh without vertices).
MeshBounds bounds(const Mesh& mesh);

// Largest distance between two vertices, exact (BOP models_info "diameter"). A branch-and-bound
// over a kd-tree of the vertices: far below the n^2 pairs on real scans.
double diameter(const Mesh& mesh);

// Sum of the triangle areas, m^2.
double surfaceArea(const Mesh& mesh);

// Replaces mesh.normals by area-weighted vertex normals. Vertices at bitwise-identical positions
// (the copies an unwelded OBJ makes along UV seams) share one normal so seams stay smooth.
void computeVertexNormals(Mesh& mesh);

// Positions and triangles only, with bitwise-identical positions as one vertex (an OBJ's copies
// along UV seams joined, so simplification keeps the surface closed there); triangles that weld
// to no area are dropped.
Mesh weldPositions(const Mesh& mesh);

// True when the surface is closed and consistently wound with outward normals (counter-clockwise
// seen from outside): after welding bitwise-identical positions every edge joins exactly two
// triangles that traverse it in opposite directions (triangles with two welded corners, which
// have no area, are ignored), and the signed volume is positive. Then every back face is hidden behind a front face from any viewpoint
// outside the mesh, so a renderer may cull back faces.
bool isClosedAndOutward(const Mesh& mesh);

// A warning text when the mesh's size says it is not in metres: a bounding-box diagonal above
// 3 m (millimetres, most likely) or below 5 mm. nullopt for plausible object sizes.
std::optional<std::string> unitWarning(const Mesh& mesh);

}  // namespace vklabel::mesh
