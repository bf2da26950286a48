#include "core/capture/openni2_stream.h"

#include <OpenNI.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "core/capture/frame_mailbox.h"
#include "core/capture/recorder.h"
#include "core/io/camera_file.h"
#include "core/types/error.h"

namespace vklabel::capture {

namespace {

// OpenNI counts initialize() against shutdown(): each user holds one session.
struct OpenniSession {
  OpenniSession() {
    const openni::Status rc = openni::OpenNI::initialize();
    VKL_CHECK(rc == openni::STATUS_OK)
        << "OpenNI2 could not start: " << openni::OpenNI::getExtendedError()
        << " (install the Debian package libopenni2-0; its drivers live in "
           "/usr/lib/x86_64-linux-gnu/OpenNI2/Drivers)";
  }
  ~OpenniSession() { openni::OpenNI::shutdown(); }
  OpenniSession(const OpenniSession&) = delete;
  OpenniSession& operator=(const OpenniSession&) = delete;
};

std::string pixelFormatName(openni::PixelFormat f) {
  switch (f) {
    case openni::PIXEL_FORMAT_DEPTH_1_MM: return "depth 1 mm";
    case openni::PIXEL_FORMAT_DEPTH_100_UM: return "depth 100 um";
    case openni::PIXEL_FORMAT_SHIFT_9_2: return "shift 9.2";
    case openni::PIXEL_FORMAT_SHIFT_9_3: return "shift 9.3";
    case openni::PIXEL_FORMAT_RGB888: return "RGB888";
    case openni::PIXEL_FORMAT_YUV422: return "YUV422";
    case openni::PIXEL_FORMAT_GRAY8: return "gray8";
    case openni::PIXEL_FORMAT_GRAY16: return "gray16";
    case openni::PIXEL_FORMAT_JPEG: return "JPEG";
    case openni::PIXEL_FORMAT_YUYV: return "YUYV";
  }
  return "format " + std::to_string(int(f));
}

std::vector<SensorMode> sensorModes(const openni::SensorInfo* info) {
  std::vector<SensorMode> modes;
  if (!info) return modes;
  const auto& list = info->getSupportedVideoModes();
  for (int i = 0; i < list.getSize(); ++i)
    modes.push_back({list[i].getResolutionX(), list[i].getResolutionY(), list[i].getFps(),
                     pixelFormatName(list[i].getPixelFormat())});
  return modes;
}

std::string modeList(const std::vector<SensorMode>& modes) {
  std::string s;
  for (const SensorMode& m : modes)
    s += (s.empty() ? "" : ", ") + std::to_string(m.width) + "x" + std::to_string(m.height) + "@" +
         std::to_string(m.fps) + " " + m.pixel_format;
  return s.empty() ? "none" : s;
}

bool isDepthFormat(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_DEPTH_100_UM;
}

// The asked size and rate in a format vklabel reads (mm depth preferred, RGB888 colour).
std::optional<openni::VideoMode> findMode(const openni::SensorInfo& info, bool depth,
                                          const Openni2Options& o) {
  std::optional<openni::VideoMode> best;
  const auto& list = info.getSupportedVideoModes();
  for (int i = 0; i < list.getSize(); ++i) {
    const openni::VideoMode& m = list[i];
    if (m.getResolutionX() != o.width || m.getResolutionY() != o.height || m.getFps() != o.fps)
      continue;
    const openni::PixelFormat f = m.getPixelFormat();
    if (depth ? !isDepthFormat(f) : f != openni::PIXEL_FORMAT_RGB888) continue;
    if (!best || f == openni::PIXEL_FORMAT_DEPTH_1_MM) best = m;
  }
  return best;
}

}  // namespace

std::vector<SensorInfo> listSensors() {
  OpenniSession session;
  openni::Array<openni::DeviceInfo> devices;
  openni::OpenNI::enumerateDevices(&devices);
  std::vector<SensorInfo> out;
  for (int i = 0; i < devices.getSize(); ++i) {
    SensorInfo s{devices[i].getUri(), devices[i].getVendor(), devices[i].getName(), {}, {}, false};
    openni::Device device;
    if (device.open(devices[i].getUri()) == openni::STATUS_OK) {
      s.depth_modes = sensorModes(device.getSensorInfo(openni::SENSOR_DEPTH));
      s.color_modes = sensorModes(device.getSensorInfo(openni::SENSOR_COLOR));
      s.registration =
          device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
      device.close();
    }
    out.push_back(std::move(s));
  }
  return out;
}

struct Openni2Stream::Impl : openni::OpenNI::DeviceDisconnectedListener {
  OpenniSession session;
  Openni2Options options;
  openni::Device device;
  openni::VideoStream depth, color;
  bool has_color = false, registered = false, synced = false, is_file = false;
  double depth_units_per_metre = 1000.0;
  CameraModel camera;
  std::string uri, description;
  FrameMailbox mailbox;
  std::atomic<bool> stopping{false}, disconnected{false};
  std::thread thread;

  explicit Impl(const Openni2Options& o);
  ~Impl() override {
    stopping = true;
    if (thread.joinable()) thread.join();
    openni::OpenNI::removeDeviceDisconnectedListener(this);
    if (is_file) {
      // OpenNI2's file player walks its stream list without a lock, in a busy loop once the file
      // has ended, while destroy() unlinks from that list: a rare crash at exit. With no stream
      // started it walks the list once per 10 ms instead, which makes a collision improbable.
      depth.stop();
      color.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    depth.destroy();
    color.destroy();
    device.close();
  }

  void onDeviceDisconnected(const openni::DeviceInfo* info) override {
    if (info && uri == info->getUri()) disconnected = true;
  }

  std::string fail(const std::string& what) const {
    return "OpenNI2 device '" + uri + "': " + what + ": " + openni::OpenNI::getExtendedError();
  }

  void openStream(openni::VideoStream& stream, openni::SensorType type, bool depth_stream);
  void setIntrinsics();
  void capture();
};

Openni2Stream::Impl::Impl(const Openni2Options& o) : options(o) {
  uri = o.uri;
  if (uri.empty()) {
    openni::Array<openni::DeviceInfo> devices;
    openni::OpenNI::enumerateDevices(&devices);
    VKL_CHECK(devices.getSize() > 0)
        << "no OpenNI2 device found: plug in a sensor (and set up udev, docs/capture.md), or "
           "give a .oni recording as the URI; `vklabel devices --sensors` lists what OpenNI2 sees";
    uri = devices[0].getUri();
  }
  VKL_CHECK(device.open(uri.c_str()) == openni::STATUS_OK)
      << fail("cannot open") << " (`vklabel devices --sensors` lists the devices)";
  is_file = device.isFile();
  if (is_file) device.getPlaybackControl()->setRepeatEnabled(false);

  openStream(depth, openni::SENSOR_DEPTH, true);
  has_color = device.hasSensor(openni::SENSOR_COLOR);
  if (has_color) openStream(color, openni::SENSOR_COLOR, false);
  if (has_color && !is_file &&
      device.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
    registered = device.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR) ==
                 openni::STATUS_OK;
  if (has_color && !is_file) synced = device.setDepthColorSyncEnabled(true) == openni::STATUS_OK;
  setIntrinsics();

  VKL_CHECK(depth.start() == openni::STATUS_OK) << fail("cannot start the depth stream");
  if (has_color) {
    VKL_CHECK(color.start() == openni::STATUS_OK) << fail("cannot start the colour stream");
  }

  std::ostringstream d;
  d << "OpenNI2 " << (is_file ? "recording" : "device") << " '" << uri << "' ("
    << device.getDeviceInfo().getVendor() << " " << device.getDeviceInfo().getName() << "), "
    << camera.intrinsics.width << "x" << camera.intrinsics.height << " @ " << camera.fps
    << " Hz, " << (has_color ? "colour" : "no colour") << ", registration "
    << (registered ? "on" : "off") << ", frame sync " << (synced ? "on" : "off");
  description = d.str();
  // Last: a constructor that throws runs no destructor to remove the listener.
  openni::OpenNI::addDeviceDisconnectedListener(this);
  thread = std::thread([this] { capture(); });
}

void Openni2Stream::Impl::openStream(openni::VideoStream& stream, openni::SensorType type,
                                     bool depth_stream) {
  const char* name = depth_stream ? "depth" : "colour";
  VKL_CHECK(stream.create(device, type) == openni::STATUS_OK)
      << fail(std::string("cannot create the ") + name + " stream");
  if (is_file) {  // a recording plays in the mode it was recorded in
    const openni::VideoMode m = stream.getVideoMode();
    VKL_CHECK(!depth_stream || isDepthFormat(m.getPixelFormat()))
        << "OpenNI2 recording '" << uri << "': depth stream in "
        << pixelFormatName(m.getPixelFormat()) << " (vklabel reads depth in 1 mm or 100 um)";
    VKL_CHECK(depth_stream || m.getPixelFormat() == openni::PIXEL_FORMAT_RGB888)
        << "OpenNI2 recording '" << uri << "': colour stream in "
        << pixelFormatName(m.getPixelFormat()) << " (vklabel reads RGB888)";
    if (depth_stream)
      depth_units_per_metre = m.getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM ? 1e4 : 1e3;
    return;
  }
  const openni::SensorInfo& info = stream.getSensorInfo();
  const auto mode = findMode(info, depth_stream, options);
  VKL_CHECK(mode) << "OpenNI2 device '" << uri << "' has no " << name << " mode "
                  << options.width << "x" << options.height << "@" << options.fps
                  << " (it has: " << modeList(sensorModes(&info))
                  << "); pick one with --width, --height, --fps";
  VKL_CHECK(stream.setVideoMode(*mode) == openni::STATUS_OK)
      << fail(std::string("cannot set the ") + name + " mode");
  if (depth_stream)
    depth_units_per_metre = mode->getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM ? 1e4 : 1e3;
  // Mirroring is a property some drivers lack; where it exists it must be off, since fusion
  // needs the true geometry.
  if (stream.isPropertySupported(openni::STREAM_PROPERTY_MIRRORING)) {
    VKL_CHECK(stream.setMirroringEnabled(false) == openni::STATUS_OK)
        << fail(std::string("cannot turn mirroring off on the ") + name + " stream");
  }
}

void Openni2Stream::Impl::setIntrinsics() {
  const openni::VideoMode m = depth.getVideoMode();
  camera.intrinsics.width = m.getResolutionX();
  camera.intrinsics.height = m.getResolutionY();
  camera.fps = m.getFps();
  camera.depth_units_per_metre = depth_units_per_metre;
  if (!options.camera_file.empty()) {
    camera = io::readCameraFile(options.camera_file).toModel(camera);
    VKL_CHECK(camera.intrinsics.width == m.getResolutionX() &&
              camera.intrinsics.height == m.getResolutionY())
        << options.camera_file << ": camera is " << camera.intrinsics.width << "x"
        << camera.intrinsics.height << " but the device streams " << m.getResolutionX() << "x"
        << m.getResolutionY();
    camera.depth_units_per_metre = depth_units_per_metre;  // the stream's unit, not the file's
    return;
  }
  // Registered depth lies in the colour camera's image: its fields of view are the ones.
  const openni::VideoStream& s = registered ? color : depth;
  const double hfov = s.getHorizontalFieldOfView(), vfov = s.getVerticalFieldOfView();
  VKL_CHECK(hfov > 0 && vfov > 0) << "OpenNI2 device '" << uri << "' reports no field of view: "
                                  << "give the intrinsics with --camera FILE";
  Intrinsics& k = camera.intrinsics;
  k.fx = 0.5 * k.width / std::tan(0.5 * hfov);
  k.fy = 0.5 * k.height / std::tan(0.5 * vfov);
  k.cx = 0.5 * (k.width - 1);  // pixel centres at integers
  k.cy = 0.5 * (k.height - 1);
}

// The capture thread: pairs each depth frame with the colour frame of the same time and posts
// the pair. A depth frame left without a partner is dropped; the gap it leaves in the frame
// indices counts it as lost.
void Openni2Stream::Impl::capture() {
  const int timeout_ms = 100;  // how often stop() and disconnects are noticed
  const uint64_t tolerance_us = uint64_t(5e5 / std::max(1.0, camera.fps));
  const int file_frames = is_file ? device.getPlaybackControl()->getNumberOfFrames(depth) : 0;
  openni::VideoStream* streams[2] = {&depth, &color};
  std::optional<openni::VideoFrameRef> pending_depth, pending_color;
  struct Posted {
    int device_index;
    uint64_t timestamp_us;
    int sequence;  // StreamFrame's frame.index
  };
  std::optional<Posted> last;
  uint64_t depth_frames = 0;
  auto last_frame = Clock::now();
  try {
    while (!stopping) {
      // Frames the device sent before it was unplugged are still taken; then the stream ends.
      const bool unplugged = disconnected;
      int ready = -1;
      const openni::Status rc =
          openni::OpenNI::waitForAnyStream(streams, has_color ? 2 : 1, &ready, unplugged ? 0 : timeout_ms);
      VKL_CHECK(!unplugged || rc == openni::STATUS_OK) << "OpenNI2 device '" << uri << "' was disconnected";
      if (rc == openni::STATUS_TIME_OUT) {
        const double idle = std::chrono::duration<double>(Clock::now() - last_frame).count();
        // Sensors take a moment to send their first frame after start().
        const double limit = depth_frames == 0 ? std::max(5.0, options.timeout_s) : options.timeout_s;
        if (is_file && (idle > limit || (file_frames > 0 && int(depth_frames) >= file_frames)))
          break;  // the recording has ended
        VKL_CHECK(idle < limit) << "OpenNI2 device '" << uri << "': no frame for " << limit
                                << " s (disconnected?)";
        continue;
      }
      VKL_CHECK(rc == openni::STATUS_OK) << fail("waiting for frames failed");
      openni::VideoFrameRef frame;
      VKL_CHECK(streams[ready]->readFrame(&frame) == openni::STATUS_OK) << fail("reading a frame failed");
      last_frame = Clock::now();
      if (ready == 0) ++depth_frames;
      // A depth frame replaced here before its colour came is lost: the gap in the indices of
      // posted frames counts it.
      (ready == 0 ? pending_depth : pending_color) = frame;
      if (!pending_depth || (has_color && !pending_color)) continue;
      if (has_color) {
        const uint64_t td = pending_depth->getTimestamp(), tc = pending_color->getTimestamp();
        if ((td > tc ? td - tc : tc - td) > tolerance_us) {
          // No partner for the older one: drop it, keep the newer.
          (td < tc ? pending_depth : pending_color).reset();
          continue;
        }
      }
      const openni::VideoFrameRef& d = *pending_depth;
      const int index = d.getFrameIndex();
      uint64_t lost = 0;
      if (last && index > last->device_index) {
        lost = uint64_t(index - last->device_index - 1);
      } else if (last && d.getTimestamp() > last->timestamp_us) {
        // A driver that does not number its frames: gaps in time count.
        const double periods = double(d.getTimestamp() - last->timestamp_us) * 1e-6 * camera.fps;
        lost = uint64_t(std::max(0L, std::lround(periods) - 1));
      }
      const int sequence = last ? last->sequence + 1 + int(lost) : 0;
      last = Posted{index, d.getTimestamp(), sequence};

      StreamFrame out;
      out.arrival = last_frame;
      const int w = d.getWidth(), h = d.getHeight();
      out.raw_depth = ImageU16(w, h);
      for (int v = 0; v < h; ++v)
        std::memcpy(out.raw_depth.row(v),
                    static_cast<const uint8_t*>(d.getData()) + size_t(v) * d.getStrideInBytes(),
                    size_t(w) * 2);
      Frame& f = out.frame;
      f.index = sequence;
      f.timestamp = double(d.getTimestamp()) * 1e-6;
      f.intrinsics = camera.intrinsics;
      f.depth = ImageF32(w, h);
      for (size_t i = 0; i < out.raw_depth.data.size(); ++i)
        f.depth.data[i] = float(double(out.raw_depth.data[i]) / depth_units_per_metre);
      if (has_color) {
        const openni::VideoFrameRef& c = *pending_color;
        VKL_CHECK(c.getWidth() == w && c.getHeight() == h)
            << "OpenNI2 device '" << uri << "': colour frame is " << c.getWidth() << "x"
            << c.getHeight() << " but depth is " << w << "x" << h;
        f.color = ImageRgb8(w, h);
        for (int v = 0; v < h; ++v)
          std::memcpy(f.color.row(v),
                      static_cast<const uint8_t*>(c.getData()) + size_t(v) * c.getStrideInBytes(),
                      size_t(w) * 3);
      }
      pending_depth.reset();
      pending_color.reset();
      mailbox.post(std::move(out), lost);
    }
    mailbox.close();
  } catch (...) {
    mailbox.close(std::current_exception());
  }
}

Openni2Stream::Openni2Stream(const Openni2Options& options)
    : impl_(std::make_unique<Impl>(options)) {}
Openni2Stream::~Openni2Stream() = default;

std::string Openni2Stream::describe() const { return impl_->description; }
const CameraModel& Openni2Stream::camera() const { return impl_->camera; }
void Openni2Stream::attach(FrameSink* sink) { impl_->mailbox.attach(sink); }
std::optional<StreamFrame> Openni2Stream::next() { return impl_->mailbox.take(); }
void Openni2Stream::stop() { impl_->stopping = true; }
StreamStats Openni2Stream::stats() const { return impl_->mailbox.stats(); }

namespace {

// OpenNI writes the .oni from its own thread and queue; push() only counts what went by.
class OniRecorder final : public Recorder {
 public:
  OniRecorder(std::string path, openni::VideoStream& depth, openni::VideoStream* color)
      : path_(std::move(path)) {
    VKL_CHECK(recorder_.create(path_.c_str()) == openni::STATUS_OK)
        << path_ << ": cannot create the recording: " << openni::OpenNI::getExtendedError();
    VKL_CHECK(recorder_.attach(depth, false) == openni::STATUS_OK &&
              (!color || recorder_.attach(*color, false) == openni::STATUS_OK))
        << path_ << ": cannot attach the streams: " << openni::OpenNI::getExtendedError();
    VKL_CHECK(recorder_.start() == openni::STATUS_OK)
        << path_ << ": cannot start recording: " << openni::OpenNI::getExtendedError();
  }
  ~OniRecorder() override { recorder_.destroy(); }

  void push(const StreamFrame&) override {
    std::lock_guard lock(mutex_);
    if (!closed_) ++stats_.written;
  }
  RecorderStats close() override {
    std::lock_guard lock(mutex_);
    if (!closed_) {
      closed_ = true;
      recorder_.stop();
      recorder_.destroy();  // writes the file's index and closes it
    }
    return stats_;
  }
  RecorderStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }
  const std::string& path() const override { return path_; }

 private:
  std::string path_;
  openni::Recorder recorder_;
  mutable std::mutex mutex_;
  bool closed_ = false;
  RecorderStats stats_;
};

}  // namespace

std::unique_ptr<Recorder> Openni2Stream::recordOni(const std::string& path) {
  return std::make_unique<OniRecorder>(path, impl_->depth, impl_->has_color ? &impl_->color : nullptr);
}

}  // namespace vklabel::capture
