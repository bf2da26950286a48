#pragma once
// Writes the plain-folder log format (docs/formats.md): camera.yaml, depth/NNNNNN.png (uint16,
// the camera's depth units), color/NNNNNN.jpg (stored JPEG bytes copied) or .png,
// timestamps.txt, and groundtruth.txt (TUM format) when given.
#include <string>
#include <vector>

#include "core/types/frame.h"
#include "core/types/intrinsics.h"
#include "core/types/trajectory.h"

namespace vklabel::io {

// Files go to "<folder>.tmp-<pid>", renamed to `folder` by close().
class FolderWriter {
 public:
  // `folder` must be missing or empty. Depth is stored in camera.depth_units_per_metre units.
  FolderWriter(std::string folder, const CameraModel& camera);
  ~FolderWriter();  // without close() (an error on the way): removes the partial folder
  FolderWriter(const FolderWriter&) = delete;
  FolderWriter& operator=(const FolderWriter&) = delete;

  void write(const Frame& frame);
  void setGroundTruth(const Trajectory& trajectory) { ground_truth_ = trajectory; }
  // Writes timestamps.txt, groundtruth.txt and camera.yaml, then renames the folder.
  void close();
  size_t frames() const { return timestamps_.size(); }

 private:
  std::string folder_, tmp_;
  bool closed_ = false;
  CameraModel camera_;
  std::vector<double> timestamps_;
  Trajectory ground_truth_;
};

}  // namespace vklabel::io
