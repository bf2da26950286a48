#pragma once
// ElasticFusion / Kintinuous .klg logs (Logger2's layout), read and written byte-compatibly.
//
// Layout (all little-endian, no padding):
//   int32 frame_count
//   per frame: int64 timestamp (microseconds), int32 depth_size, int32 image_size,
//              depth_size bytes of depth, image_size bytes of colour.
// Depth: uint16 millimetres, row-major, zlib-compressed (compress2); depth_size == w*h*2 means
// stored raw. Colour: JPEG; image_size == w*h*3 means raw RGB; 0 means no colour.
// Logger2 hands OpenNI's RGB buffer to an encoder that takes BGR, so a standard decoder shows
// its JPEGs with red and blue swapped and ElasticFusion swaps them back after decoding. vklabel
// follows that convention ("bgr", the default) unless the camera file beside the log says
// klg_jpeg_channels: rgb.
// The resolution is not in the file: it comes from the camera file beside the log (X.yaml,
// X.yml, X.json, camera.yaml, camera.json) or ElasticFusion's defaults, 640x480 with
// fx = fy = 528, cx = 320, cy = 240, depth in millimetres.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "core/types/frame.h"
#include "core/types/intrinsics.h"

namespace vklabel::io {

CameraModel klgDefaultCamera();
// Camera files looked for beside a .klg, in order.
std::vector<std::string> klgCameraCandidates(const std::string& klg_path);

struct KlgWriterOptions {
  int jpeg_quality = 90;  // Logger2's quality
  // Copy a stored JPEG (Frame::color_stored) unchanged instead of re-encoding with swapped channels: no second
  // lossy encode, but the JPEGs then hold standard colours, so the camera file beside the log
  // says klg_jpeg_channels: rgb (vklabel honours it; ElasticFusion needs its -f flag).
  bool keep_jpeg = false;
};

// Writes a .klg frame by frame. Data goes to "<path>.tmp-<pid>"; close() patches the frame
// count, renames it to `path` and writes the camera file <path without .klg>.yaml beside it.
class KlgWriter {
 public:
  KlgWriter(std::string path, const CameraModel& camera, KlgWriterOptions options = {});
  ~KlgWriter();  // without close() (an error on the way): removes the partial file
  KlgWriter(const KlgWriter&) = delete;
  KlgWriter& operator=(const KlgWriter&) = delete;

  // Depth is stored in millimetres (ElasticFusion's unit); its size must match the camera.
  void write(const Frame& frame);
  void close();
  size_t frames() const { return frames_; }

 private:
  std::string path_, tmp_;
  CameraModel camera_;
  KlgWriterOptions options_;
  FILE* file_ = nullptr;
  size_t frames_ = 0;
  std::vector<uint8_t> depth_buf_;
};

}  // namespace vklabel::io
