// A virtual OpenNI2 sensor for the tests: an OpenNI2 driver plug-in that streams a log as a
// PS1080-like device would, depth (1 mm) and RGB888 colour of the same time at the log's
// timestamps. OpenNI2 loads it from the Drivers folder beside the libOpenNI2.so it was loaded
// from (tests/capture/CMakeLists.txt builds that folder). Set up through the environment, read
// when OpenNI2 initialises:
//   VKLABEL_VSENSOR_LOG               the log (any format vklabel reads); unset = no device
//   VKLABEL_VSENSOR_FRAMES            frames to stream (default: the log's; more loops it)
//   VKLABEL_VSENSOR_DISCONNECT_AFTER  the device unplugs itself after this many frames
//   VKLABEL_VSENSOR_DROP_EVERY        every Nth frame is lost on the device (its number skipped)
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/io/frame_source.h"

#define XN_NEW(type, arg) new type(arg)
#define XN_DELETE(p) delete (p)
#include <Driver/OniDriverAPI.h>

namespace {

using vklabel::Frame;

constexpr const char* kUri = "vklabel-virtual://sensor";

long envInt(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

class VirtualDevice;

class VirtualStream final : public oni::driver::StreamBase {
 public:
  VirtualStream(VirtualDevice& device, OniSensorType type) : device_(device), type_(type) {}
  OniStatus start() override;
  void stop() override;
  bool running() const { return running_; }
  OniSensorType type() const { return type_; }

  OniBool isPropertySupported(int id) override {
    return id == ONI_STREAM_PROPERTY_VIDEO_MODE || id == ONI_STREAM_PROPERTY_HORIZONTAL_FOV ||
           id == ONI_STREAM_PROPERTY_VERTICAL_FOV || id == ONI_STREAM_PROPERTY_MIRRORING ||
           id == ONI_STREAM_PROPERTY_STRIDE || id == ONI_STREAM_PROPERTY_CROPPING ||
           (type_ == ONI_SENSOR_DEPTH && (id == ONI_STREAM_PROPERTY_MAX_VALUE ||
                                          id == ONI_STREAM_PROPERTY_MIN_VALUE));
  }
  OniStatus getProperty(int id, void* data, int* size) override;
  OniStatus setProperty(int id, const void* data, int size) override;

  OniVideoMode mode() const;
  void deliver(const Frame& frame, int index, uint64_t timestamp_us);

 private:
  template <typename T>
  static OniStatus put(const T& value, void* data, int* size) {
    if (*size != int(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &value, sizeof(T));
    return ONI_STATUS_OK;
  }

  VirtualDevice& device_;
  OniSensorType type_;
  std::atomic<bool> running_{false};
};

class VirtualDevice final : public oni::driver::DeviceBase {
 public:
  VirtualDevice(std::unique_ptr<vklabel::io::FrameSource> log, OniDeviceInfo info,
                oni::driver::DeviceDisconnectedCallback disconnected, void* cookie)
      : log_(std::move(log)), info_(info), disconnected_(disconnected), cookie_(cookie) {
    const auto& k = log_->camera().intrinsics;
    for (int s = 0; s < 2; ++s) {
      modes_[s] = {s == 0 ? ONI_PIXEL_FORMAT_DEPTH_1_MM : ONI_PIXEL_FORMAT_RGB888, k.width,
                   k.height, int(std::lround(log_->camera().fps))};
      sensors_[s] = {s == 0 ? ONI_SENSOR_DEPTH : ONI_SENSOR_COLOR, 1, &modes_[s]};
    }
    frames_ = size_t(envInt("VKLABEL_VSENSOR_FRAMES", long(log_->size())));
    disconnect_after_ = envInt("VKLABEL_VSENSOR_DISCONNECT_AFTER", -1);
    drop_every_ = envInt("VKLABEL_VSENSOR_DROP_EVERY", 0);
  }
  ~VirtualDevice() override { halt(); }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_;
    *count = 2;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type != ONI_SENSOR_DEPTH && type != ONI_SENSOR_COLOR) return nullptr;
    return new VirtualStream(*this, type);
  }
  void destroyStream(oni::driver::StreamBase* stream) override {
    std::lock_guard lock(mutex_);
    for (auto*& s : streams_)
      if (s == stream) s = nullptr;
    delete stream;
  }

  OniBool isImageRegistrationModeSupported(OniImageRegistrationMode) override { return TRUE; }
  OniBool isPropertySupported(int id) override { return id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION; }
  OniStatus getProperty(int id, void* data, int* size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || *size != int(sizeof(int)))
      return ONI_STATUS_NOT_SUPPORTED;
    std::memcpy(data, &registration_, sizeof(int));
    return ONI_STATUS_OK;
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id != ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION || size != int(sizeof(int)))
      return ONI_STATUS_NOT_SUPPORTED;
    std::memcpy(&registration_, data, sizeof(int));
    return ONI_STATUS_OK;
  }

  const OniVideoMode& mode(OniSensorType type) const { return modes_[type == ONI_SENSOR_DEPTH ? 0 : 1]; }
  const vklabel::Intrinsics& intrinsics() const { return log_->camera().intrinsics; }

  // The first started stream starts the clock; both streams share it.
  void started(VirtualStream* stream) {
    std::lock_guard lock(mutex_);
    streams_[stream->type() == ONI_SENSOR_DEPTH ? 0 : 1] = stream;
    if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
  }
  void halt() {
    stopping_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run() {
    const size_t n = log_->size();
    const double t0 = log_->timestamp(0);
    const double loop_s = log_->timestamp(n - 1) - t0 + 1.0 / log_->camera().fps;
    const auto start = std::chrono::steady_clock::now();
    for (size_t k = 0; k < frames_ && !stopping_; ++k) {
      if (disconnect_after_ >= 0 && k == size_t(disconnect_after_)) {
        disconnected_(&info_, cookie_);
        return;
      }
      if (drop_every_ > 0 && (k + 1) % size_t(drop_every_) == 0) continue;
      const double t = log_->timestamp(k % n) - t0 + double(k / n) * loop_s;
      const Frame frame = log_->read(k % n);
      std::this_thread::sleep_until(start + std::chrono::duration<double>(t));
      const uint64_t t_us = uint64_t(std::llround(t * 1e6));
      std::lock_guard lock(mutex_);
      for (VirtualStream* s : streams_)
        if (s && s->running()) s->deliver(frame, int(k + 1), t_us);
    }
  }

  std::unique_ptr<vklabel::io::FrameSource> log_;
  OniDeviceInfo info_;
  oni::driver::DeviceDisconnectedCallback disconnected_;
  void* cookie_;
  OniVideoMode modes_[2];
  OniSensorInfo sensors_[2];
  size_t frames_ = 0;
  long disconnect_after_ = -1, drop_every_ = 0;
  int registration_ = ONI_IMAGE_REGISTRATION_OFF;
  std::mutex mutex_;
  VirtualStream* streams_[2] = {nullptr, nullptr};
  std::atomic<bool> stopping_{false};
  std::thread thread_;
};

OniStatus VirtualStream::start() {
  running_ = true;
  device_.started(this);
  return ONI_STATUS_OK;
}
void VirtualStream::stop() { running_ = false; }
OniVideoMode VirtualStream::mode() const { return device_.mode(type_); }

OniStatus VirtualStream::getProperty(int id, void* data, int* size) {
  const OniVideoMode m = mode();
  const auto& k = device_.intrinsics();
  switch (id) {
    case ONI_STREAM_PROPERTY_VIDEO_MODE: return put(m, data, size);
    case ONI_STREAM_PROPERTY_HORIZONTAL_FOV: return put(float(2 * std::atan(0.5 * k.width / k.fx)), data, size);
    case ONI_STREAM_PROPERTY_VERTICAL_FOV: return put(float(2 * std::atan(0.5 * k.height / k.fy)), data, size);
    case ONI_STREAM_PROPERTY_MIRRORING: return put(OniBool(FALSE), data, size);
    case ONI_STREAM_PROPERTY_STRIDE:
      return put(int(m.resolutionX * (type_ == ONI_SENSOR_DEPTH ? 2 : 3)), data, size);
    // OpenNI 2.2's file player drops frames of a recording that lacks the cropping property.
    case ONI_STREAM_PROPERTY_CROPPING: return put(OniCropping{FALSE, 0, 0, m.resolutionX, m.resolutionY}, data, size);
    case ONI_STREAM_PROPERTY_MAX_VALUE: return put(int(10000), data, size);
    case ONI_STREAM_PROPERTY_MIN_VALUE: return put(int(0), data, size);
  }
  return ONI_STATUS_NOT_SUPPORTED;
}

OniStatus VirtualStream::setProperty(int id, const void* data, int size) {
  if (id == ONI_STREAM_PROPERTY_MIRRORING && size == int(sizeof(OniBool))) {
    OniBool on = FALSE;
    std::memcpy(&on, data, sizeof on);
    return on ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;  // a log cannot be mirrored
  }
  if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == int(sizeof(OniVideoMode))) {
    OniVideoMode asked;
    std::memcpy(&asked, data, sizeof asked);
    const OniVideoMode m = mode();
    const bool same = asked.pixelFormat == m.pixelFormat && asked.resolutionX == m.resolutionX &&
                      asked.resolutionY == m.resolutionY && asked.fps == m.fps;
    return same ? ONI_STATUS_OK : ONI_STATUS_NOT_SUPPORTED;
  }
  return ONI_STATUS_NOT_SUPPORTED;
}

void VirtualStream::deliver(const Frame& frame, int index, uint64_t timestamp_us) {
  OniFrame* out = getServices().acquireFrame();
  if (!out) return;
  const OniVideoMode m = mode();
  const int w = m.resolutionX, h = m.resolutionY;
  out->frameIndex = index;
  out->timestamp = timestamp_us;
  out->videoMode = m;
  out->width = w;
  out->height = h;
  out->cropOriginX = out->cropOriginY = 0;
  out->croppingEnabled = FALSE;
  out->sensorType = type_;
  if (type_ == ONI_SENSOR_DEPTH) {
    out->stride = w * 2;
    auto* d = static_cast<uint16_t*>(out->data);
    for (size_t i = 0; i < size_t(w) * h; ++i) {
      const double mm = double(frame.depth.data[i]) * 1000.0;
      d[i] = mm > 0 && mm < 65534.5 ? uint16_t(std::lround(mm)) : 0;
    }
  } else {
    out->stride = w * 3;
    if (frame.color.empty())
      std::memset(out->data, 0, size_t(w) * h * 3);
    else
      std::memcpy(out->data, frame.color.data.data(), size_t(w) * h * 3);
  }
  out->dataSize = out->stride * h;
  raiseNewFrame(out);
  getServices().releaseFrame(out);
}

class VirtualDriver final : public oni::driver::DriverBase {
 public:
  explicit VirtualDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state, void* cookie) override {
    DriverBase::initialize(connected, disconnected, state, cookie);
    disconnected_ = disconnected;
    cookie_ = cookie;
    const char* log = std::getenv("VKLABEL_VSENSOR_LOG");
    if (!log || !*log) return ONI_STATUS_OK;  // no device
    log_ = log;
    std::memset(&info_, 0, sizeof info_);
    std::strncpy(info_.uri, kUri, sizeof info_.uri - 1);
    std::strncpy(info_.vendor, "vklabel", sizeof info_.vendor - 1);
    std::strncpy(info_.name, "virtual sensor", sizeof info_.name - 1);
    deviceConnected(&info_);
    return ONI_STATUS_OK;
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char*) override {
    if (log_.empty() || std::strcmp(uri, kUri) != 0) return nullptr;
    try {
      return new VirtualDevice(vklabel::io::openLog(log_), info_, disconnected_, cookie_);
    } catch (const std::exception& e) {
      getServices().errorLoggerAppend("virtual sensor: %s", e.what());
      return nullptr;
    }
  }
  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }
  OniStatus tryDevice(const char* uri) override {
    return !log_.empty() && std::strcmp(uri, kUri) == 0 ? ONI_STATUS_OK : ONI_STATUS_ERROR;
  }
  // Depth and colour of one frame are delivered together, so they are always in sync.
  void* enableFrameSync(oni::driver::StreamBase**, int) override { return this; }
  void disableFrameSync(void*) override {}
  void shutdown() override {}

 private:
  std::string log_;
  OniDeviceInfo info_{};
  oni::driver::DeviceDisconnectedCallback disconnected_ = nullptr;
  void* cookie_ = nullptr;
};

}  // namespace

ONI_EXPORT_DRIVER(VirtualDriver)
