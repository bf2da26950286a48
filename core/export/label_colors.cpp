#include "core/export/label_colors.h"

#include <cmath>

#include "core/types/error.h"

namespace vklabel::exporters {

std::array<uint8_t, 3> labelColor(uint32_t id) {
  if (id == 0) return {0, 0, 0};
  // Golden-angle hues: neighbouring ids get clearly different colours.
  const double h = std::fmod(double(id) * 137.508, 360.0) / 60.0;
  const double s = 0.85, v = 0.95;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), mval = v - c;
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {uint8_t((r + mval) * 255 + 0.5), uint8_t((g + mval) * 255 + 0.5), uint8_t((b + mval) * 255 + 0.5)};
}

ImageRgb8 colorLabels(const ImageU16& ids, const ImageRgb8* rgb) {
  VKL_CHECK(!rgb || (rgb->width == ids.width && rgb->height == ids.height))
      << "colorLabels: camera image " << rgb->width << "x" << rgb->height << " vs labels " << ids.width << "x"
      << ids.height;
  ImageRgb8 out(ids.width, ids.height);
  // Ids come in runs: a pixel's colour is computed only where the id changes.
  uint16_t last = 0;
  std::array<uint8_t, 3> c = labelColor(0);
  for (int v = 0; v < ids.height; ++v) {
    const uint16_t* id = ids.row(v);
    const uint8_t* base = rgb ? rgb->row(v) : nullptr;
    uint8_t* dst = out.row(v);
    for (int u = 0; u < ids.width; ++u, dst += 3) {
      if (id[u] != last) last = id[u], c = labelColor(last);
      for (int ch = 0; ch < 3; ++ch) {
        const int b = base ? base[3 * u + ch] : 0;
        dst[ch] = id[u] == 0 ? uint8_t(b) : uint8_t(base ? (b + c[size_t(ch)] + 1) / 2 : c[size_t(ch)]);
      }
    }
  }
  return out;
}

}  // namespace vklabel::exporters
