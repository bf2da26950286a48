#include "core/fusion/surfel_codec.h"

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>

namespace vklabel::fusion {

namespace {

// GLSL's pack built-ins round to nearest (lavapipe: to even), as nearbyint does by default.
int16_t packSnorm(float v) { return int16_t(std::nearbyint(std::clamp(v, -1.0f, 1.0f) * 32767.0f)); }
float unpackSnorm(uint16_t v) { return std::max(float(int16_t(v)) / 32767.0f, -1.0f); }

Eigen::Vector2f octWrap(const Eigen::Vector2f& v) {
  return Eigen::Vector2f((1.0f - std::abs(v.y())) * (v.x() >= 0.0f ? 1.0f : -1.0f),
                         (1.0f - std::abs(v.x())) * (v.y() >= 0.0f ? 1.0f : -1.0f));
}

}  // namespace

uint32_t packHalf2(float low, float high) {
  return uint32_t(std::bit_cast<uint16_t>(Eigen::half(low))) | (uint32_t(std::bit_cast<uint16_t>(Eigen::half(high))) << 16);
}

Eigen::Vector2f unpackHalf2(uint32_t packed) {
  return Eigen::Vector2f(float(std::bit_cast<Eigen::half>(uint16_t(packed & 0xffff))),
                         float(std::bit_cast<Eigen::half>(uint16_t(packed >> 16))));
}

uint32_t encodeNormal(const Eigen::Vector3f& n_in) {
  const Eigen::Vector3f n = n_in / (std::abs(n_in.x()) + std::abs(n_in.y()) + std::abs(n_in.z()));
  const Eigen::Vector2f e = n.z() >= 0.0f ? Eigen::Vector2f(n.head<2>()) : octWrap(n.head<2>());
  return uint32_t(uint16_t(packSnorm(e.x()))) | (uint32_t(uint16_t(packSnorm(e.y()))) << 16);
}

Eigen::Vector3f decodeNormal(uint32_t packed) {
  const Eigen::Vector2f e(unpackSnorm(uint16_t(packed & 0xffff)), unpackSnorm(uint16_t(packed >> 16)));
  Eigen::Vector3f n(e.x(), e.y(), 1.0f - std::abs(e.x()) - std::abs(e.y()));
  if (n.z() < 0.0f) n.head<2>() = octWrap(n.head<2>());
  return n.normalized();
}

SurfelValues decodeSurfel(const layout::Surfel& s) {
  SurfelValues v;
  v.position = {s.x, s.y, s.z};
  v.normal = decodeNormal(s.normal);
  const Eigen::Vector2f cr = unpackHalf2(s.conf_radius);
  v.confidence = cr.x();
  v.radius = cr.y();
  v.color = s.color;
  v.init_time = s.init_time;
  v.last_seen = s.last_seen;
  return v;
}

layout::Surfel encodeSurfel(const SurfelValues& v) {
  return layout::Surfel{v.position.x(), v.position.y(), v.position.z(), packHalf2(v.confidence, v.radius),
                        encodeNormal(v.normal), v.color, v.init_time, v.last_seen};
}

}  // namespace vklabel::fusion
