#pragma once
// The fused map as the CPU sees it: surfels in creation order (the GPU map keeps that order;
// see docs/fusion.md), world frame, metres.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace vklabel {

struct SurfelPoint {
  Eigen::Vector3f position;
  Eigen::Vector3f normal;
  Eigen::Matrix<uint8_t, 3, 1> color;
  float radius = 0.0f;      // metres
  float confidence = 0.0f;  // accumulated measurement weight
  uint32_t init_time = 0;   // frame of creation
  uint32_t last_seen = 0;   // frame of the last fusion
};

struct SurfelMap {
  std::vector<SurfelPoint> surfels;
};

}  // namespace vklabel
