#pragma once
// Private to vklabel_io: the per-format openers behind openLog() and what they share.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/io/camera_file.h"
#include "core/io/frame_source.h"
#include "core/types/image.h"

namespace vklabel::io::detail {

// The camera of a log: format defaults, replaced by a camera file (LogOptions::camera_file, else
// the first of `candidates` that exists), then by the single LogOptions overrides.
struct ResolvedCamera {
  CameraModel model;
  std::string origin;               // for `vklabel info`
  std::optional<CameraFile> file;   // the camera file that was read, if any
  std::string file_path;            // and its path
  std::string warning;              // FrameSource::cameraWarning()
};
ResolvedCamera resolveCamera(const std::string& log, const CameraModel& defaults,
                             const std::string& default_origin,
                             const std::vector<std::string>& candidates,
                             const LogOptions& options);

// Stored depth -> metres; 0 and 65535 (7-Scenes' "no reading") become 0 = invalid.
// saw_max, when given, is set to whether a sample was 65535 (read as invalid, like 0).
ImageF32 depthToMetres(const ImageU16& raw, double units_per_metre, bool* saw_max = nullptr);
// Throws "<what>: depth image is WxH but the camera is WxH" when the sizes differ.
void checkDepthSize(const std::string& what, int width, int height, const Intrinsics& camera);

// One frame of a log stored as image files.
struct ImagePair {
  double timestamp = 0;  // seconds
  std::string depth;     // 16-bit PNG
  std::string color;     // PNG or JPEG; empty = no colour
};

// Every folder format (TUM, 7-Scenes, Open3D/Redwood, plain folder) is a list of image pairs.
class ImageListSource final : public FrameSource {
 public:
  ImageListSource(LogFormat format, std::string path, std::vector<ImagePair> frames,
                  ResolvedCamera camera, std::optional<Trajectory> ground_truth);
  LogFormat format() const override { return format_; }
  const std::string& path() const override { return path_; }
  size_t size() const override { return frames_.size(); }
  Frame read(size_t index) override;
  double timestamp(size_t index) const override;
  const CameraModel& camera() const override { return camera_.model; }
  std::optional<Trajectory> groundTruth() const override { return ground_truth_; }
  std::string cameraOrigin() const override { return camera_.origin; }
  std::string cameraWarning() const override { return camera_.warning; }

 private:
  LogFormat format_;
  std::string path_;
  std::vector<ImagePair> frames_;
  ResolvedCamera camera_;
  std::optional<Trajectory> ground_truth_;
};

std::unique_ptr<FrameSource> openTum(const std::string& folder, const LogOptions& options);
std::unique_ptr<FrameSource> openSevenScenes(const std::string& folder, const LogOptions& options);
// Open3D/Redwood (format defaults) and plain folder (camera file required): one layout.
std::unique_ptr<FrameSource> openImageFolder(const std::string& folder, LogFormat format,
                                             const LogOptions& options);
std::unique_ptr<FrameSource> openKlg(const std::string& path, const LogOptions& options);

// TUM rgb.txt / depth.txt: "timestamp filename" lines, '#' comments.
struct StampedFile {
  double timestamp = 0;
  std::string file;  // as written, relative to the folder
};
std::vector<StampedFile> readTumFileList(const std::string& path);
// TUM's associate.py: every (rgb, depth) pair with |t_rgb - t_depth| < max_difference, sorted by
// (difference, t_rgb, t_depth), taken greedily so each timestamp is used once. Returns
// (rgb index, depth index) pairs sorted by depth timestamp.
std::vector<std::pair<size_t, size_t>> associateTimestamps(const std::vector<double>& rgb,
                                                           const std::vector<double>& depth,
                                                           double max_difference = 0.02);

// The data lines of a list file (rgb.txt, timestamps.txt): fn(tokens, line number, line) for every
// line with tokens before any '#'. Throws "<path>: cannot open".
void forEachListLine(const std::string& path,
                     const std::function<void(const std::vector<std::string>& tokens, int line_number,
                                              const std::string& line)>& fn);

// Reads "one timestamp per line" files (timestamps.txt): '#' comments, blank lines skipped.
std::vector<double> readTimestampList(const std::string& path);

}  // namespace vklabel::io::detail
