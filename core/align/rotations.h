#pragma once
// Rotation sets for global pose searches.
#include <Eigen/Geometry>
#include <vector>

namespace vklabel::align {

// n rotations spread evenly over SO(3): super-Fibonacci spirals (Alexa, CVPR 2022), deterministic.
// For n = 200 any rotation is ~21 degrees from the nearest one on average, at most ~35 (random
// sets: 24 and 50; tests/align).
std::vector<Eigen::Matrix3d> uniformRotations(int n);

// The 24 rotations that map coordinate axes onto coordinate axes (the cube's rotation group):
// the likely relations between two frames of one object that differ by a re-export.
std::vector<Eigen::Matrix3d> axisRotations();

}  // namespace vklabel::align
