#pragma once
// RGB-D sensors through OpenNI2 (Debian's libopenni2: the PS1080 driver for Kinect v1 / Xtion /
// Carmine, vendors' drivers for others, and OniFile for .oni recordings, whose URI is their path).
// OpenNI's headers stay in the .cpp: users of this library need no OpenNI include path.
#include <memory>
#include <string>
#include <vector>

#include "core/capture/frame_stream.h"

namespace vklabel::capture {

class Recorder;

struct SensorMode {
  int width = 0, height = 0, fps = 0;
  std::string pixel_format;  // "depth 1 mm", "RGB888", ...
};

struct SensorInfo {
  std::string uri, vendor, name;
  std::vector<SensorMode> depth_modes, color_modes;
  bool registration = false;  // hardware depth-to-colour registration
};

// Every device the OpenNI2 drivers see now. Throws vklabel::Error when OpenNI2 cannot start.
std::vector<SensorInfo> listSensors();

struct Openni2Options {
  std::string uri;  // empty = the first device
  int width = 640, height = 480, fps = 30;
  // A camera file (docs/formats.md) for the intrinsics; empty = from the device's fields of view.
  std::string camera_file;
  // Seconds without a frame before the device counts as gone (at least 5 before the first).
  double timeout_s = 2.0;
};

// One depth stream (and a colour stream when the device has one) in the asked mode, with
// hardware registration and frame sync where the device offers them and mirroring off. Each
// depth frame is paired with the colour frame of the same time; gaps in the device's frame
// numbers count as lost. A .oni file plays once at its recorded speed and then ends.
class Openni2Stream final : public FrameStream {
 public:
  explicit Openni2Stream(const Openni2Options& options);
  ~Openni2Stream() override;

  std::string describe() const override;
  const CameraModel& camera() const override;
  void attach(FrameSink* sink) override;
  std::optional<StreamFrame> next() override;
  void stop() override;
  StreamStats stats() const override;

  // A recorder that lets OpenNI write the device's own streams to a .oni (openni::Recorder,
  // lossless); what it pushes is only counted.
  std::unique_ptr<Recorder> recordOni(const std::string& path);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vklabel::capture
