#include "core/io/frame_ops.h"

#include <algorithm>

#include "core/types/error.h"

namespace vklabel::io {

Frame downsampleFrame(Frame f, int factor) {
  VKL_CHECK(factor >= 1) << "downsample factor must be >= 1, got " << factor;
  if (factor == 1) return f;
  VKL_CHECK(f.depth.width % factor == 0 && f.depth.height % factor == 0)
      << "frame " << f.index << ": " << f.depth.width << "x" << f.depth.height << " is not divisible by " << factor;
  Frame out;
  out.index = f.index;
  out.timestamp = f.timestamp;
  const int w = f.depth.width / factor, h = f.depth.height / factor;
  Intrinsics K = f.intrinsics;
  const double s = 1.0 / factor;
  K.fx *= s, K.fy *= s;
  K.cx = (K.cx + 0.5) * s - 0.5;
  K.cy = (K.cy + 0.5) * s - 0.5;
  K.width = w, K.height = h;
  out.intrinsics = K;
  out.depth = ImageF32(w, h, 0.0f);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      float nearest = 0.0f, sum = 0.0f;
      int n = 0;
      for (int dv = 0; dv < factor; ++dv)
        for (int du = 0; du < factor; ++du) {
          const float d = f.depth.at(u * factor + du, v * factor + dv);
          if (d <= 0.0f) continue;
          if (nearest == 0.0f || d < nearest) nearest = d;
        }
      if (nearest == 0.0f) continue;
      // Average only the samples on the nearest surface, so depth edges do not blend.
      for (int dv = 0; dv < factor; ++dv)
        for (int du = 0; du < factor; ++du) {
          const float d = f.depth.at(u * factor + du, v * factor + dv);
          if (d > 0.0f && d - nearest < 0.03f) sum += d, ++n;
        }
      out.depth.at(u, v) = sum / float(n);
    }
  if (!f.color.empty() && f.color.width == f.depth.width && f.color.height == f.depth.height) {
    out.color = ImageRgb8(w, h);
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u)
        for (int c = 0; c < 3; ++c) {
          int sum = 0;
          for (int dv = 0; dv < factor; ++dv)
            for (int du = 0; du < factor; ++du) sum += f.color.at(u * factor + du, v * factor + dv, c);
          out.color.at(u, v, c) = uint8_t(sum / (factor * factor));
        }
  }
  return out;
}

}  // namespace vklabel::io
