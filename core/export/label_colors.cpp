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
  for (int v = 0; v < ids.height; ++v)
    for (int u = 0; u < ids.width; ++u) {
      const uint16_t id = ids.at(u, v);
      const auto c = labelColor(id);
      for (int ch = 0; ch < 3; ++ch) {
        const int base = rgb ? rgb->at(u, v, ch) : 0;
        out.at(u, v, ch) = id == 0 ? uint8_t(base) : uint8_t(rgb ? (base + c[ch] + 1) / 2 : c[ch]);
      }
    }
  return out;
}

}  // namespace vklabel::exporters
