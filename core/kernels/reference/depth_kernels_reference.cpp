#include "core/kernels/reference/depth_kernels_reference.h"

#include <algorithm>
#include <cmath>

namespace vklabel::kernels {

namespace {
float bilateralDepth(const ImageF32& img, int u, int v, const BilateralConfig& c) {
  float d = img.at(u, v);
  return (d >= c.depth_min_m && d <= c.depth_max_m) ? d : 0.0f;
}

Eigen::Vector3f backProject(const Intrinsics& K, int u, int v, float d) {
  return {float((u - K.cx) / K.fx) * d, float((v - K.cy) / K.fy) * d, d};
}
}  // namespace

ImageF32 bilateralFilterReference(const ImageF32& depth, const BilateralConfig& c) {
  ImageF32 out(depth.width, depth.height, 0.0f);
  const float inv_s = 1.0f / (2.0f * c.sigma_space_px * c.sigma_space_px);
  const float inv_d = 1.0f / (2.0f * c.sigma_depth_m * c.sigma_depth_m);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float centre = bilateralDepth(depth, x, y, c);
      if (centre <= 0.0f) continue;
      float sum = 0.0f, wsum = 0.0f;
      for (int v = std::max(y - c.radius, 0); v <= std::min(y + c.radius, depth.height - 1); ++v)
        for (int u = std::max(x - c.radius, 0); u <= std::min(x + c.radius, depth.width - 1); ++u) {
          if (c.lattice == 2 && ((u - x) + (v - y)) % 2 != 0) continue;
          if (c.lattice == 4 && ((u - x) % 2 != 0 || (v - y) % 2 != 0)) continue;
          const float d = bilateralDepth(depth, u, v, c);
          if (d <= 0.0f) continue;
          const float ds = float((u - x) * (u - x) + (v - y) * (v - y));
          const float dd = d - centre;
          const float w = std::exp(-ds * inv_s - dd * dd * inv_d);
          sum += w * d;
          wsum += w;
        }
      out.at(x, y) = sum / wsum;
    }
  return out;
}

ImageF32 pyramidDownReference(const ImageF32& in, PyramidKind kind, float max_depth_diff_m) {
  static const float kBinomial[5] = {1, 4, 6, 4, 1};
  ImageF32 out(PyramidDown::outSize(in.width), PyramidDown::outSize(in.height), 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      const float centre = in.at(2 * x, 2 * y);
      if (kind == PyramidKind::Depth && centre <= 0.0f) continue;
      if (kind == PyramidKind::Intensity && centre < 0.0f) {
        out.at(x, y) = -1.0f;
        continue;
      }
      float sum = 0.0f, wsum = 0.0f;
      for (int dy = -2; dy <= 2; ++dy) {
        const int v = 2 * y + dy;
        if (v < 0 || v >= in.height) continue;
        for (int dx = -2; dx <= 2; ++dx) {
          const int u = 2 * x + dx;
          if (u < 0 || u >= in.width) continue;
          const float val = in.at(u, v);
          if (kind == PyramidKind::Depth && (val <= 0.0f || std::abs(val - centre) > max_depth_diff_m)) continue;
          if (kind == PyramidKind::Intensity && val < 0.0f) continue;
          const float w = kBinomial[dx + 2] * kBinomial[dy + 2];
          sum += w * val;
          wsum += w;
        }
      }
      out.at(x, y) = sum / wsum;
    }
  return out;
}

void vertexNormalReference(const ImageF32& depth, const Intrinsics& K, std::vector<Eigen::Vector4f>& vertices,
                           std::vector<Eigen::Vector4f>& normals) {
  const int w = depth.width, h = depth.height;
  vertices.assign(size_t(w) * h, Eigen::Vector4f::Zero());
  normals.assign(size_t(w) * h, Eigen::Vector4f::Zero());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float d = depth.at(x, y);
      if (d <= 0.0f) continue;
      const size_t i = size_t(y) * w + x;
      const Eigen::Vector3f v00 = backProject(K, x, y, d);
      vertices[i] = Eigen::Vector4f(v00.x(), v00.y(), v00.z(), 1.0f);
      if (x + 1 >= w || y + 1 >= h) continue;
      const float d10 = depth.at(x + 1, y), d01 = depth.at(x, y + 1);
      if (d10 <= 0.0f || d01 <= 0.0f) continue;
      Eigen::Vector3f n = (backProject(K, x + 1, y, d10) - v00).cross(backProject(K, x, y + 1, d01) - v00);
      const float len = n.norm();
      if (len <= 0.0f) continue;
      n /= len;
      if (n.dot(v00) > 0.0f) n = -n;
      normals[i] = Eigen::Vector4f(n.x(), n.y(), n.z(), 1.0f);
    }
}

}  // namespace vklabel::kernels
