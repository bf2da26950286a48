// CPU references of the prediction and fusion kernels (see fusion_reference.h). Each function
// follows its shader step by step in float, so a reader can check one against the other.
#include "core/fusion/reference/fusion_reference.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace vklabel::fusion {

namespace {

constexpr uint32_t kEmpty = VKL_EMPTY_KEY;

// A rigid transform as the shaders get it: 3x4 float, from the double pose (packTransform).
struct RigidF {
  Eigen::Matrix3f R;
  Eigen::Vector3f t;
  explicit RigidF(const Eigen::Isometry3d& T) : R(T.linear().cast<float>()), t(T.translation().cast<float>()) {}
  Eigen::Vector3f point(const Eigen::Vector3f& p) const { return R * p + t; }
  Eigen::Vector3f vector(const Eigen::Vector3f& v) const { return R * v; }
  Eigen::Vector3f inversePoint(const Eigen::Vector3f& p) const { return R.transpose() * (p - t); }
};

Eigen::Vector3f unpackRgb(uint32_t rgb8) {
  return Eigen::Vector3f(float(rgb8 & 0xff), float((rgb8 >> 8) & 0xff), float((rgb8 >> 16) & 0xff)) / 255.0f;
}
// Rounds to nearest as GLSL's pack built-ins do.
uint32_t packRgb(const Eigen::Vector3f& c) {
  uint32_t out = 0;
  for (int k = 0; k < 3; ++k) out |= uint32_t(std::nearbyint(std::clamp(c[k], 0.0f, 1.0f) * 255.0f)) << (8 * k);
  return out;
}

Eigen::Vector3f unitRay(const Intrinsics& K, int u, int v) {
  return Eigen::Vector3f((float(u) - float(K.cx)) / float(K.fx), (float(v) - float(K.cy)) / float(K.fy), 1.0f);
}

bool predicted(const SurfelValues& s, const PredictView& view) {
  return !(s.confidence < view.min_conf) && view.time - s.last_seen <= view.config.active_window;
}

// predict_splat.comp's loop: calls hit(pixel, surfel index, ray depth,
// centre distance in pixels) for every pixel whose ray meets a predicted surfel's disc.
template <class Hit>
void forEachSplatPixel(const std::vector<Surfel>& surfels, const PredictView& view, Hit&& hit) {
  const Intrinsics& K = view.K;
  const float fx = float(K.fx), fy = float(K.fy), cx = float(K.cx), cy = float(K.cy);
  const RigidF T_camera_world(view.T_world_camera.inverse());
  for (size_t i = 0; i < surfels.size(); ++i) {
    const SurfelValues s = decodeSurfel(surfels[i]);
    if (!predicted(s, view)) continue;
    const Eigen::Vector3f c = T_camera_world.point(s.position);
    if (c.z() <= 0.05f) continue;  // behind or at the camera
    const float u = fx * c.x() / c.z() + cx, v = fy * c.y() / c.z() + cy;
    // Square of half-size ceil(radius in pixels), capped at max_splat_px, around the projection.
    const int half_px = int(std::min(std::ceil(s.radius * fx / c.z()), view.config.max_splat_px));
    const int u0 = int(std::lround(u)), v0 = int(std::lround(v));
    const Eigen::Vector3f n = T_camera_world.vector(s.normal);
    const float nc = n.dot(c);
    for (int dv = -half_px; dv <= half_px; ++dv)
      for (int du = -half_px; du <= half_px; ++du) {
        const int uu = u0 + du, vv = v0 + dv;
        if (uu < 0 || vv < 0 || uu >= K.width || vv >= K.height) continue;
        const Eigen::Vector3f ray = unitRay(K, uu, vv);
        const float nd = n.dot(ray);
        if (std::abs(nd) < 1e-3f) continue;  // ray (nearly) in the disc plane
        const float t = nc / nd;             // ray depth where it meets the plane
        // Within the disc; a disc covers at least half a pixel so that small surfels leave no holes.
        if (t <= 0.05f || (t * ray - c).norm() > std::max(s.radius, 0.5f * c.z() / fx)) continue;
        hit(size_t(vv) * size_t(K.width) + size_t(uu), uint32_t(i), t,
            (Eigen::Vector2f(u, v) - Eigen::Vector2f(float(uu), float(vv))).norm());
      }
  }
}

// Measurement weight of a pixel (fuse_update / fuse_append): exp(-gamma^2 / (2 * 0.6^2)),
// gamma = distance from the principal point / its distance from pixel (0, 0).
float measurementWeight(const Intrinsics& K, uint32_t pix) {
  const Eigen::Vector2f c(float(K.cx), float(K.cy));
  const Eigen::Vector2f uv(float(pix % uint32_t(K.width)), float(pix / uint32_t(K.width)));
  const float gamma = (uv - c).norm() / c.norm();
  return std::exp(-gamma * gamma / (2.0f * 0.36f));
}

// Surface covered by one pixel at camera point v with normal n, widened at oblique views (at
// most 1 / 0.3 times).
float measurementRadius(const Intrinsics& K, const Eigen::Vector3f& v, const Eigen::Vector3f& n) {
  const float cosv = std::max(std::abs(n.dot(v.normalized())), 0.3f);
  return 1.41421356f * v.z() / (float(K.fx) * cosv);
}

}  // namespace

float luma(uint32_t rgb8) { return unpackRgb(rgb8).dot(Eigen::Vector3f(0.299f, 0.587f, 0.114f)); }

std::vector<uint64_t> splatKeysReference(const std::vector<Surfel>& surfels, const PredictView& view) {
  std::vector<uint64_t> keys(size_t(view.K.width) * view.K.height, ~uint64_t(0));
  const uint32_t drop = splatDepthDropBits(view.config.splat_depth_tolerance);
  const uint32_t max_dq = (1u << (32 - VKL_SPLAT_INDEX_BITS)) - 2u;  // the low word stays below VKL_EMPTY_KEY
  forEachSplatPixel(surfels, view, [&](size_t pix, uint32_t i, float t, float centre_px) {
    const uint32_t dq = std::min(uint32_t(centre_px * 16.0f), max_dq);
    const uint64_t key = (uint64_t(std::bit_cast<uint32_t>(t) >> drop) << 32) | ((dq << VKL_SPLAT_INDEX_BITS) | i);
    keys[pix] = std::min(keys[pix], key);
  });
  return keys;
}

PredictedMaps predictGatherReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keys,
                                     const PredictView& view) {
  const Intrinsics& K = view.K;
  const size_t n = size_t(K.width) * K.height;
  PredictedMaps m;
  m.index.assign(n, kEmpty);
  m.vertex.assign(n, Eigen::Vector4f::Zero());
  m.normal.assign(n, Eigen::Vector4f::Zero());
  m.color.assign(n, 0u);
  m.intensity.assign(n, -1.0f);
  const RigidF T_camera_world(view.T_world_camera.inverse());
  for (size_t pix = 0; pix < n; ++pix) {
    if (keys[pix] == kEmpty) continue;
    const uint32_t id = keys[pix] & ((1u << VKL_SPLAT_INDEX_BITS) - 1u);
    const SurfelValues s = decodeSurfel(surfels[id]);
    // The vertex is where this pixel's ray meets the surfel's disc plane, not its centre.
    const Eigen::Vector3f c = T_camera_world.point(s.position), nc = T_camera_world.vector(s.normal);
    const Eigen::Vector3f ray = unitRay(K, int(pix % size_t(K.width)), int(pix / size_t(K.width)));
    const Eigen::Vector3f hit = (nc.dot(c) / nc.dot(ray)) * ray;
    m.index[pix] = id;
    m.vertex[pix] = T_camera_world.inversePoint(hit).homogeneous();
    m.normal[pix] = s.normal.homogeneous();
    m.color[pix] = s.color;
    m.intensity[pix] = luma(s.color);
  }
  return m;
}

void mapSubsampleReference(const std::vector<Eigen::Vector4f>& vertex, const std::vector<Eigen::Vector4f>& normal,
                           int width, int height, std::vector<Eigen::Vector4f>& vertex_out,
                           std::vector<Eigen::Vector4f>& normal_out) {
  const int w = width / 2, h = height / 2;
  vertex_out.resize(size_t(w) * h);
  normal_out.resize(size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t src = size_t(2 * y) * width + size_t(2 * x), dst = size_t(y) * w + x;
      vertex_out[dst] = vertex[src];
      normal_out[dst] = normal[src];
    }
}

std::vector<uint32_t> predictRefreshReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keys,
                                              const std::vector<uint32_t>& pixel_surfels,
                                              const std::vector<uint32_t>& remap, uint32_t first_new, float min_conf) {
  auto predicted = [&](uint32_t before) {
    if (before == kEmpty || remap[before] == kEmpty) return kEmpty;
    return decodeSurfel(surfels[remap[before]]).confidence >= min_conf ? remap[before] : kEmpty;
  };
  std::vector<uint32_t> out(keys.size());
  for (size_t pix = 0; pix < keys.size(); ++pix) {
    const uint32_t own = pixel_surfels[pix];
    uint32_t id = predicted(own != kEmpty && own >= first_new ? own : kEmpty);
    if (id == kEmpty) id = predicted(keys[pix] == kEmpty ? kEmpty : keys[pix] & ((1u << VKL_SPLAT_INDEX_BITS) - 1u));
    out[pix] = id;
  }
  return out;
}

std::vector<float> intensityReference(const std::vector<uint32_t>& rgb8) {
  std::vector<float> out(rgb8.size());
  std::transform(rgb8.begin(), rgb8.end(), out.begin(), luma);
  return out;
}

Association fuseAssociateReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& index_map,
                                   const FuseView& view) {
  const Intrinsics& K = view.K;
  const int W = K.width, H = K.height;
  const FusionConfig& c = view.config;
  const float cos_angle = float(std::cos(c.fuse_angle_threshold_deg * 3.14159265358979323846 / 180.0));
  const RigidF T(view.T_world_camera);
  Association a;
  a.claims.assign(surfels.size(), kEmpty);
  a.new_flags.assign(size_t(W) * H, 0u);
  a.chosen.assign(size_t(W) * H, kEmpty);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const uint32_t pix = uint32_t(y * W + x);
      const Eigen::Vector4f& v = view.raw_vertex[pix];
      const Eigen::Vector4f& n = view.normal[pix];
      if (!(v.w() > 0.0f && n.w() > 0.0f && v.z() <= c.depth_cutoff_m)) continue;
      const Eigen::Vector3f vw = T.point(v.head<3>()), nw = T.vector(n.head<3>());
      const Eigen::Vector3f ray = (vw - T.t).normalized();
      uint32_t best = kEmpty;
      float best_conf = -1.0f, best_dist = 1e30f;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = x + du, vv = y + dv;
          if (uu < 0 || vv < 0 || uu >= W || vv >= H) continue;
          const uint32_t id = index_map[size_t(vv) * W + uu];
          if (id == kEmpty) continue;
          const SurfelValues s = decodeSurfel(surfels[id]);
          const Eigen::Vector3f d = s.position - vw;
          const float along = d.dot(ray);
          if (std::abs(along) > c.fuse_depth_window_m) continue;
          if (s.normal.dot(nw) < cos_angle) continue;
          const float perp = (d - along * ray).norm();
          if (s.confidence > best_conf || (s.confidence == best_conf && perp < best_dist)) {
            best = id;
            best_conf = s.confidence;
            best_dist = perp;
          }
        }
      a.chosen[pix] = best;
      if (best == kEmpty)
        a.new_flags[pix] = 1u;
      else
        a.claims[best] = std::min(a.claims[best], pix);  // the first pixel claims the surfel
    }
  return a;
}

void fuseUpdateReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& claims, const FuseView& view) {
  const RigidF T(view.T_world_camera);
  for (size_t i = 0; i < surfels.size(); ++i) {
    const uint32_t pix = claims[i];
    if (pix == kEmpty) continue;
    SurfelValues s = decodeSurfel(surfels[i]);
    const Eigen::Vector3f v = view.raw_vertex[pix].head<3>(), n = view.normal[pix].head<3>();
    const float w = measurementWeight(view.K, pix), r = measurementRadius(view.K, v, n);
    // A measurement much coarser than the surfel only confirms it.
    if (r <= 1.5f * s.radius) {
      const float a = s.confidence / (s.confidence + w), b = w / (s.confidence + w);
      s.position = a * s.position + b * T.point(v);
      s.normal = (a * s.normal + b * T.vector(n)).normalized();
      s.color = packRgb(a * unpackRgb(s.color) + b * unpackRgb(view.color[pix]));
      s.radius = std::min(s.radius, r);
    }
    s.confidence = std::min(s.confidence + w, 60000.0f);  // stays below the half-float maximum
    s.last_seen = view.time;
    surfels[i] = encodeSurfel(s);
  }
}

uint32_t fuseAppendReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& new_flags,
                             const FuseView& view) {
  const RigidF T(view.T_world_camera);
  uint32_t added = 0;
  for (uint32_t pix = 0; pix < new_flags.size() && surfels.size() < view.capacity; ++pix) {
    if (!new_flags[pix]) continue;
    const Eigen::Vector3f v = view.raw_vertex[pix].head<3>(), n = view.normal[pix].head<3>();
    SurfelValues s;
    s.position = T.point(v);
    s.normal = T.vector(n);  // encodeNormal normalises
    s.confidence = measurementWeight(view.K, pix);
    s.radius = measurementRadius(view.K, v, n);
    s.color = view.color[pix] & 0x00ffffffu;
    s.init_time = s.last_seen = view.time;
    surfels.push_back(encodeSurfel(s));
    ++added;
  }
  return added;
}

std::vector<uint32_t> pixelSurfelsReference(const Association& a, uint32_t first_new, uint32_t added) {
  std::vector<uint32_t> out = a.chosen;
  uint32_t rank = 0;
  for (size_t pix = 0; pix < out.size() && rank < added; ++pix)
    if (a.new_flags[pix]) out[pix] = first_new + rank++;
  return out;
}

std::vector<uint32_t> fuseCleanupReference(const std::vector<Surfel>& surfels, const FuseView& view) {
  const Intrinsics& K = view.K;
  const FusionConfig& c = view.config;
  const RigidF T(view.T_world_camera);
  std::vector<uint32_t> keep(surfels.size(), 1u);
  for (size_t i = 0; i < surfels.size(); ++i) {
    const SurfelValues s = decodeSurfel(surfels[i]);
    if (s.confidence >= c.confidence_threshold) continue;  // stable surfels stay
    if (view.time - s.last_seen > c.unstable_window) {     // not confirmed in time
      keep[i] = 0;
      continue;
    }
    // Free-space violation: not seen this frame, yet clearly in front of the measured surface
    // at its pixel (the sensor looks through it).
    const Eigen::Vector3f p = T.inversePoint(s.position);
    if (!(p.z() > 0.0f)) continue;
    const int u = int(std::lround(float(K.fx) * p.x() / p.z() + float(K.cx)));
    const int v = int(std::lround(float(K.fy) * p.y() / p.z() + float(K.cy)));
    if (u < 0 || v < 0 || u >= K.width || v >= K.height) continue;
    const Eigen::Vector4f& m = view.raw_vertex[size_t(v) * K.width + u];
    if (m.w() > 0.0f && p.z() < m.z() - c.fuse_depth_window_m && s.last_seen != view.time) keep[i] = 0;
  }
  return keep;
}

std::vector<Surfel> surfelGatherReference(const std::vector<Surfel>& surfels, const std::vector<uint32_t>& keep) {
  std::vector<Surfel> out;
  for (size_t i = 0; i < surfels.size(); ++i)
    if (keep[i]) out.push_back(surfels[i]);
  return out;
}

std::vector<uint32_t> surfelRemapReference(const std::vector<uint32_t>& keep) {
  std::vector<uint32_t> remap(keep.size(), kEmpty);
  uint32_t kept = 0;
  for (size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) remap[i] = kept++;
  return remap;
}

FusionStats fuseReference(std::vector<Surfel>& surfels, const std::vector<uint32_t>& index_map, const FuseView& view) {
  FusionStats stats;
  const Association a = fuseAssociateReference(surfels, index_map, view);
  fuseUpdateReference(surfels, a.claims, view);
  const size_t wanted = size_t(std::count(a.new_flags.begin(), a.new_flags.end(), 1u));
  stats.map_full = wanted > view.capacity - surfels.size();
  stats.added = fuseAppendReference(surfels, a.new_flags, view);
  const std::vector<uint32_t> keep = fuseCleanupReference(surfels, view);
  const size_t before = surfels.size();
  surfels = surfelGatherReference(surfels, keep);
  stats.removed = uint32_t(before - surfels.size());
  return stats;
}

}  // namespace vklabel::fusion
