#pragma once
// One RGB-D frame as every stage sees it: metric depth, 8-bit RGB, time and camera.
#include <cstdint>
#include <string>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel {

// An image's bytes exactly as its file stored them, kept only when they decode to the frame's
// image with no conversion: writers copy them instead of encoding again (no second lossy encode
// of a JPEG, no PNG encode).
struct StoredImage {
  enum class Codec { None, Jpeg, Png };
  Codec codec = Codec::None;
  std::vector<uint8_t> bytes;
};

struct Frame {
  int index = 0;            // 0-based position in the log
  double timestamp = 0.0;   // seconds
  ImageF32 depth;           // metres, 0 = invalid
  ImageRgb8 color;          // RGB, same size as depth (may be empty when a log has no colour)
  Intrinsics intrinsics;
  // `color` as its file stored it: a JPEG, or an 8-bit RGB PNG (see StoredImage).
  StoredImage color_stored;
  // `depth` as its file stored it, a 16-bit grey PNG in depth_stored_units_per_metre with no
  // sample of 65535 (which reads as no depth, as 0 does): a writer of depth in those units copies
  // it instead of encoding.
  StoredImage depth_stored;
  double depth_stored_units_per_metre = 0.0;
};

}  // namespace vklabel
