#pragma once
// Triangulation of planar polygons with holes by ear clipping (Eberly, "Triangulation by Ear
// Clipping", 2002), holes first bridged into their outer polygon. Used to close the bottom of a
// cut-out object.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace vklabel::mesh::detail {

// `loops` index into `points`: outer boundaries counter-clockwise, holes clockwise (the winding
// decides which is which); each hole belongs to the smallest outer loop containing it, and a hole
// inside no outer loop is ignored. Returns counter-clockwise triangles of indices into `points`.
// Self-intersecting input still gives triangles covering roughly the region (the ear search falls
// back to the least bad ear), never an endless loop.
std::vector<std::array<int, 3>> fillPolygons(const std::vector<Eigen::Vector2d>& points,
                                             const std::vector<std::vector<int>>& loops);

// Twice the signed area of a loop (positive = counter-clockwise).
double signedArea2(const std::vector<Eigen::Vector2d>& points, const std::vector<int>& loop);

}  // namespace vklabel::mesh::detail
