#pragma once
// Mesh simplification by edge collapse with quadric errors (meshoptimizer's meshopt_simplify,
// Garland & Heckbert 1997), keeping the topology: a closed mesh stays closed.
#include <cstddef>

#include "core/types/mesh.h"

namespace vklabel::mesh {

struct SimplifyOptions {
  size_t target_triangles = 20000;  // stop at this count (or before, at max_error_m)
  double max_error_m = 0.001;       // largest surface deviation a collapse may cause
};

struct SimplifyResult {
  Mesh mesh;             // the kept vertices (with their colours, UVs, normals) and triangles
  double error_m = 0.0;  // the deviation meshoptimizer reports for the result
};

// Returns the mesh unchanged when it already has at most target_triangles. Vertex attributes are
// kept as they are (a collapse moves no vertex), normals are recomputed from the new triangles.
SimplifyResult simplify(const Mesh& mesh, const SimplifyOptions& options = {});

}  // namespace vklabel::mesh
