#pragma once
// One RGB-D frame as every stage sees it: metric depth, 8-bit RGB, time and camera.
#include <cstdint>
#include <string>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel {

struct Frame {
  int index = 0;            // 0-based position in the log
  double timestamp = 0.0;   // seconds
  ImageF32 depth;           // metres, 0 = invalid
  ImageRgb8 color;          // RGB, same size as depth (may be empty when a log has no colour)
  Intrinsics intrinsics;
  // The colour image exactly as stored, when it was JPEG: lets converters copy it without a
  // second lossy encode. Empty otherwise.
  std::vector<uint8_t> color_jpeg;
};

}  // namespace vklabel
