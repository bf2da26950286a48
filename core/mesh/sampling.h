#pragma once
// Dense surface samples of a mesh, for ICP and crops.
#include <cstdint>
#include <vector>

#include "core/types/mesh.h"

namespace vklabel::mesh {

// Points on the surface with about 1/spacing_m^2 points per m^2: each triangle gets
// floor(area/spacing^2) points plus one more with the probability of the remainder, each uniform in
// the triangle. This stratification keeps the count within a point per triangle of the expectation
// and spreads points more evenly than plain area-weighted draws. Normals are the triangle's
// (counter-clockwise winding = outside), exact for the plane the point lies on. The result depends
// only on the mesh, spacing and seed (own float conversion, no std:: distributions).
std::vector<SurfacePoint> sampleSurface(const Mesh& mesh, double spacing_m, uint32_t seed);

}  // namespace vklabel::mesh
