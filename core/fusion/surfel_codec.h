#pragma once
// The CPU side of the 32-byte GPU surfel (layout.h's Surfel): half-float confidence and radius,
// octahedral normals in two snorm16, RGB8, as GLSL's pack built-ins and fusion_common.glsl
// encode them. Used to read maps back and to build maps on the CPU (benchmarks, references).
#include <Eigen/Core>
#include <cstdint>

#include "core/fusion/layout.h"

namespace vklabel::fusion {

uint32_t packHalf2(float low, float high);       // packHalf2x16 (round to nearest even)
Eigen::Vector2f unpackHalf2(uint32_t packed);     // unpackHalf2x16
uint32_t encodeNormal(const Eigen::Vector3f& n);  // octahedral, 2 x snorm16
Eigen::Vector3f decodeNormal(uint32_t packed);    // unit length

// A surfel's fields decoded (what the 32 packed bytes mean).
struct SurfelValues {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  // world, metres
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();   // world, unit
  float confidence = 0.0f;
  float radius = 0.0f;  // metres
  uint32_t color = 0;   // RGB8
  uint32_t init_time = 0, last_seen = 0;
};
SurfelValues decodeSurfel(const layout::Surfel& s);
layout::Surfel encodeSurfel(const SurfelValues& v);

}  // namespace vklabel::fusion
