// Procedural table and room: textured boxes with per-face UVs and generated textures.
#include <cmath>
#include <random>

#include "core/synth/synth.h"

namespace vklabel::synth {

namespace {
// Smooth value noise in [0, 1] on a periodic grid (textures tile).
struct ValueNoise {
  int n;
  std::vector<float> grid;
  ValueNoise(int cells, uint32_t seed) : n(cells), grid(size_t(cells) * cells) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    for (float& g : grid) g = uni(rng);
  }
  float at(float x, float y) const {
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    const float fx = x - x0, fy = y - y0;
    auto g = [&](int i, int j) { return grid[size_t(((j % n) + n) % n) * n + ((i % n) + n) % n]; };
    auto s = [](float t) { return t * t * (3 - 2 * t); };
    const float a = g(x0, y0) + (g(x0 + 1, y0) - g(x0, y0)) * s(fx);
    const float b = g(x0, y0 + 1) + (g(x0 + 1, y0 + 1) - g(x0, y0 + 1)) * s(fx);
    return a + (b - a) * s(fy);
  }
};
}  // namespace

ImageRgb8 woodTexture(int size, uint32_t seed) {
  ImageRgb8 t(size, size);
  ValueNoise coarse(8, seed), fine(64, seed + 1);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      const float x = float(u) / size, y = float(v) / size;
      // Grain along x, warped by noise; plank seams every 1/4 of the texture.
      const float warp = coarse.at(x * 8, y * 8) * 6.0f;
      const float grain = 0.5f + 0.5f * std::sin((y * 40.0f + warp) * 3.14159f);
      const float seam = (std::fmod(y * 4.0f, 1.0f) < 0.015f) ? 0.55f : 1.0f;
      const float f = (0.75f + 0.25f * grain) * (0.85f + 0.3f * fine.at(x * 64, y * 64)) * seam;
      t.at(u, v, 0) = uint8_t(std::clamp(170.0f * f, 0.0f, 255.0f));
      t.at(u, v, 1) = uint8_t(std::clamp(115.0f * f, 0.0f, 255.0f));
      t.at(u, v, 2) = uint8_t(std::clamp(70.0f * f, 0.0f, 255.0f));
    }
  return t;
}

ImageRgb8 tileTexture(int size, uint32_t seed) {
  ImageRgb8 t(size, size);
  ValueNoise noise(32, seed);
  for (int v = 0; v < size; ++v)
    for (int u = 0; u < size; ++u) {
      const int tu = u * 4 / size, tv = v * 4 / size;
      const bool grout = (u % (size / 4)) < 3 || (v % (size / 4)) < 3;
      const float base = ((tu + tv) % 2) ? 0.78f : 0.62f;
      const float f = grout ? 0.35f : base * (0.85f + 0.3f * noise.at(float(u) / size * 32, float(v) / size * 32));
      t.at(u, v, 0) = uint8_t(std::clamp(235.0f * f, 0.0f, 255.0f));
      t.at(u, v, 1) = uint8_t(std::clamp(225.0f * f, 0.0f, 255.0f));
      t.at(u, v, 2) = uint8_t(std::clamp(205.0f * f, 0.0f, 255.0f));
    }
  return t;
}

Mesh makeTexturedBox(const Eigen::Vector3f& size, const ImageRgb8& texture, float texture_repeat_m, bool inward) {
  Mesh m;
  m.name = inward ? "room" : "table";
  m.texture = texture;
  const Eigen::Vector3f h = size / 2;
  // Each face: origin corner, two edge vectors (counter-clockwise seen from outside).
  struct Face {
    Eigen::Vector3f o, a, b;
  };
  const Face faces[6] = {
      {{-h.x(), -h.y(), h.z()}, {size.x(), 0, 0}, {0, size.y(), 0}},    // +z
      {{-h.x(), h.y(), -h.z()}, {size.x(), 0, 0}, {0, -size.y(), 0}},   // -z
      {{-h.x(), -h.y(), -h.z()}, {size.x(), 0, 0}, {0, 0, size.z()}},   // -y
      {{h.x(), h.y(), -h.z()}, {-size.x(), 0, 0}, {0, 0, size.z()}},    // +y
      {{h.x(), -h.y(), -h.z()}, {0, size.y(), 0}, {0, 0, size.z()}},    // +x
      {{-h.x(), h.y(), -h.z()}, {0, -size.y(), 0}, {0, 0, size.z()}},   // -x
  };
  for (const Face& f : faces) {
    const int base = int(m.positions.size());
    Eigen::Vector3f n = f.a.cross(f.b).normalized();
    if (inward) n = -n;
    const Eigen::Vector2f extent(f.a.norm() / texture_repeat_m, f.b.norm() / texture_repeat_m);
    const Eigen::Vector3f corners[4] = {f.o, f.o + f.a, f.o + f.a + f.b, f.o + f.b};
    const Eigen::Vector2f uvs[4] = {{0, 0}, {extent.x(), 0}, {extent.x(), extent.y()}, {0, extent.y()}};
    for (int k = 0; k < 4; ++k) {
      m.positions.push_back(corners[k]);
      m.normals.push_back(n);
      m.uvs.push_back(uvs[k]);
    }
    if (inward) {
      m.triangles.emplace_back(base, base + 2, base + 1);
      m.triangles.emplace_back(base, base + 3, base + 2);
    } else {
      m.triangles.emplace_back(base, base + 1, base + 2);
      m.triangles.emplace_back(base, base + 2, base + 3);
    }
  }
  return m;
}

}  // namespace vklabel::synth
