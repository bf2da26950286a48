#pragma once
// One interface over every RGB-D log format. Formats are detected from the path:
//  - TUM RGB-D folder: rgb.txt + depth.txt (+ optional groundtruth.txt); depth / 5000.
//  - 7-Scenes folder: frame-NNNNNN.{color.jpg,depth.png,pose.txt}; depth in mm; 30 Hz.
//  - Open3D/Redwood folder: color/, depth/ (+ trajectory.log); depth in mm.
//  - ElasticFusion .klg file (see klg.h).
//  - Plain folder: camera.yaml|camera.json + color/ (or rgb/) + depth/.
// Intrinsics, resolution and depth scale come from the log's camera file when present
// (camera.yaml / camera.json in the folder, or <file>.yaml / .json next to a .klg), else from the
// documented per-format defaults (docs/formats.md); LogOptions overrides both.
#include <memory>
#include <optional>
#include <string>

#include "core/types/frame.h"
#include "core/types/intrinsics.h"
#include "core/types/trajectory.h"

namespace vklabel::io {

enum class LogFormat { Tum, SevenScenes, Redwood, Klg, Folder };
const char* formatName(LogFormat f);

struct LogOptions {
  std::string camera_file;  // explicit camera file; empty = look beside the log
  std::optional<int> width, height;
  std::optional<double> fx, fy, cx, cy;
  std::optional<double> depth_units_per_metre;
  std::optional<double> fps;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual LogFormat format() const = 0;
  virtual const std::string& path() const = 0;
  virtual size_t size() const = 0;
  // Random access; throws vklabel::Error naming the file/frame on unreadable or inconsistent
  // data (wrong size, truncated, corrupt).
  virtual Frame read(size_t index) = 0;
  virtual double timestamp(size_t index) const = 0;
  virtual const CameraModel& camera() const = 0;
  // Ground-truth T_world_camera per frame when the log carries it.
  virtual std::optional<Trajectory> groundTruth() const = 0;
  // Where the intrinsics came from ("camera.yaml", "format default", ...), for `vklabel info`.
  virtual std::string cameraOrigin() const = 0;
  // Set when no camera file was found and the format's defaults stand in for the sensor's
  // calibration: names the files looked for, the defaults used and how to give the real camera.
  // Commands print it once; empty otherwise (and for sources without camera files).
  virtual std::string cameraWarning() const { return {}; }
};

// Refuses folders holding part of one format (what is missing is named); a camera file in
// options makes a depth/ folder a plain folder.
LogFormat detectLogFormat(const std::string& path, const LogOptions& options = {});
std::unique_ptr<FrameSource> openLog(const std::string& path, const LogOptions& options = {});

}  // namespace vklabel::io
