#pragma once
// Camera files: pinhole intrinsics, resolution and depth scale of one RGB-D log.
//
// Readable layouts (chosen by extension, then by content; see docs/formats.md):
//  - vklabel YAML (.yaml/.yml) or JSON (.json): width, height, fx, fy, cx, cy (required),
//    depth_units_per_metre (alias depth_scale), fps, klg_jpeg_channels, color_registered (optional).
//  - Open3D PinholeCameraIntrinsic JSON: width, height, intrinsic_matrix (9 values, column-major).
//  - 7-Scenes camera-intrinsics.txt (.txt): a 3x3 K matrix, row-major; no resolution.
// Every problem throws vklabel::Error naming the file and the key.
#include <optional>
#include <string>

#include "core/types/intrinsics.h"

namespace vklabel::io {

// What a camera file states. Fields it leaves out are filled from the format defaults.
struct CameraFile {
  std::optional<int> width, height;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::optional<double> depth_units_per_metre;
  std::optional<double> fps;
  // Only meaningful beside a .klg: channel order of the stored JPEGs, "bgr" (ElasticFusion /
  // Logger2, the default) or "rgb" (standard JPEG colours). See klg.h.
  std::optional<std::string> klg_jpeg_channels;
  std::optional<bool> color_registered;  // see CameraModel

  static CameraFile fromModel(const CameraModel& camera);
  // Fills the fields the file left out from `defaults`.
  CameraModel toModel(const CameraModel& defaults) const;
};

CameraFile readCameraFile(const std::string& path);
// Writes the vklabel YAML layout (every field that is set), atomically.
void writeCameraFile(const std::string& path, const CameraFile& camera);

}  // namespace vklabel::io
