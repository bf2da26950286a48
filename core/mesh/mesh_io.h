#pragma once
// Mesh files: OBJ (+ MTL and texture), PLY (ascii / binary, either endianness), STL (ascii /
// binary) and VTK XML PolyData (.vtp: ascii, base64, appended, zlib), all in metres. Loaders never print: non-fatal problems (a missing texture, a material
// that cannot be kept) are appended to *warnings for the caller to show. Bad input throws
// vklabel::Error naming the file and the line or element. See docs/meshes.md.
#include <string>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::mesh {

// Loads .obj, .ply, .stl or .vtp by extension (case-insensitive). The result always has unit
// per-vertex normals (area-weighted from the triangles where the file has none) and at least one
// triangle ("x.obj: mesh has no triangles" otherwise). Mesh::name is the file stem.
Mesh loadMesh(const std::string& path, std::vector<std::string>* warnings = nullptr);

// Binary little-endian PLY with float x y z nx ny nz, uchar red green blue (the vertex colours,
// else the texture sampled at each vertex's UV, else the diffuse colour), float texture_u texture_v
// when the mesh has UVs, and list uchar int vertex_indices. Positions are multiplied by `scale`:
// BOP exporters pass 1000 to write millimetres.
void writePly(const std::string& path, const Mesh& mesh, double scale = 1.0);

// Writes by extension (case-insensitive), metres: .ply as writePly; .obj as OBJ + MTL named after
// the OBJ (<stem>.mtl, material <stem>, spaces in <stem> made '_') with `vt` and `vn` when the mesh has UVs and normals, the
// texture as <stem>.png (map_Kd) when it has one, else vertex colours as `v x y z r g b` when it
// has them, else the diffuse colour as the material's Kd. Existing files are replaced atomically.
void saveMesh(const std::string& path, const Mesh& mesh);

}  // namespace vklabel::mesh
