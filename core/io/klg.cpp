#include "core/io/klg.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <utility>

#include "core/io/camera_file.h"
#include "core/io/detail/sources.h"
#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/types/error.h"

// The file stores native x86 integers; reading them with memcpy is only right on little-endian.
static_assert(std::endian::native == std::endian::little, "klg I/O assumes a little-endian host");

namespace vklabel::io {

namespace fs = std::filesystem;

CameraModel klgDefaultCamera() {
  CameraModel c;
  c.intrinsics = Intrinsics{640, 480, 528.0, 528.0, 320.0, 240.0};
  c.depth_units_per_metre = 1000.0;
  c.fps = 30.0;
  return c;
}

std::vector<std::string> klgCameraCandidates(const std::string& klg_path) {
  const fs::path p(klg_path);
  const fs::path dir = p.parent_path();
  auto beside = [&](const char* ext) { return fs::path(p).replace_extension(ext).string(); };
  return {beside(".yaml"), beside(".yml"), beside(".json"), (dir / "camera.yaml").string(),
          (dir / "camera.json").string()};
}

namespace {

constexpr size_t kHeaderBytes = 8 + 4 + 4;

void swapRedBlue(ImageRgb8& img) {
  for (size_t i = 0; i < img.data.size(); i += 3) std::swap(img.data[i], img.data[i + 2]);
}

class KlgSource final : public FrameSource {
 public:
  KlgSource(const std::string& path, const LogOptions& options)
      : path_(path), fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    VKL_CHECK(fd_.fd >= 0) << path << ": cannot open: " << std::strerror(errno);
    struct stat st {};
    VKL_CHECK(::fstat(fd_.fd, &st) == 0) << path << ": cannot stat: " << std::strerror(errno);
    const uint64_t file_size = uint64_t(st.st_size);
    VKL_CHECK(file_size >= 4) << path << ": too short for a klg file (" << file_size << " bytes)";
    int32_t count = 0;
    readAt(0, &count, 4);
    VKL_CHECK(count >= 0) << path << ": negative frame count " << count << " (not a klg file?)";

    // Walk the headers once: random access later, and truncation is found at open.
    uint64_t offset = 4;
    // Reserve no more than the file can hold: the walk below names the frame where a count the
    // file does not hold runs out.
    index_.reserve(std::min(size_t(count), size_t((file_size - 4) / kHeaderBytes)));
    for (int32_t k = 0; k < count; ++k) {
      VKL_CHECK(offset + kHeaderBytes <= file_size)
          << path << ": frame " << k << ": truncated (expected " << offset + kHeaderBytes
          << " bytes, file ends at " << file_size << ")";
      uint8_t hdr[kHeaderBytes];
      readAt(offset, hdr, kHeaderBytes);
      Entry e;
      e.offset = offset + kHeaderBytes;
      std::memcpy(&e.timestamp_us, hdr, 8);
      std::memcpy(&e.depth_size, hdr + 8, 4);
      std::memcpy(&e.image_size, hdr + 12, 4);
      VKL_CHECK(e.depth_size > 0 && e.image_size >= 0)
          << path << ": frame " << k << ": bad header (depth size " << e.depth_size
          << ", image size " << e.image_size << ")";
      const uint64_t end = e.offset + uint64_t(e.depth_size) + uint64_t(e.image_size);
      VKL_CHECK(end <= file_size) << path << ": frame " << k << ": truncated (expected " << end
                                  << " bytes, file ends at " << file_size << ")";
      index_.push_back(e);
      offset = end;
    }
    VKL_CHECK(offset == file_size)
        << path << ": " << file_size - offset << " bytes after the " << count
        << " frames the header counts (a recording that was not closed?)";

    camera_ = detail::resolveCamera(
        path, klgDefaultCamera(), "format default (ElasticFusion)",
        klgCameraCandidates(path), options);
    bgr_jpeg_ = !(camera_.file && camera_.file->klg_jpeg_channels == "rgb");
  }

  LogFormat format() const override { return LogFormat::Klg; }
  const std::string& path() const override { return path_; }
  size_t size() const override { return index_.size(); }
  const CameraModel& camera() const override { return camera_.model; }
  std::optional<Trajectory> groundTruth() const override { return std::nullopt; }
  std::string cameraOrigin() const override { return camera_.origin; }
  std::string cameraWarning() const override { return camera_.warning; }

  double timestamp(size_t index) const override {
    checkIndex(index);
    return double(index_[index].timestamp_us) * 1e-6;
  }

  Frame read(size_t index) override {
    checkIndex(index);
    const Entry& e = index_[index];
    const Intrinsics& k = camera_.model.intrinsics;
    const size_t pixels = size_t(k.width) * k.height;
    std::vector<uint8_t> payload(size_t(e.depth_size) + size_t(e.image_size));
    readAt(e.offset, payload.data(), payload.size());

    Frame f;
    f.index = int(index);
    f.timestamp = double(e.timestamp_us) * 1e-6;
    f.intrinsics = k;
    ImageU16 raw(k.width, k.height);
    const size_t depth_bytes = pixels * 2;
    if (size_t(e.depth_size) == depth_bytes) {
      std::memcpy(raw.data.data(), payload.data(), depth_bytes);
    } else {
      uLongf len = uLongf(depth_bytes);
      const int rc = uncompress(reinterpret_cast<Bytef*>(raw.data.data()), &len, payload.data(),
                                uLong(e.depth_size));
      VKL_CHECK(rc != Z_DATA_ERROR) << what(index) << ": corrupt zlib depth data";
      VKL_CHECK(rc == Z_OK || rc == Z_BUF_ERROR) << what(index) << ": zlib error " << rc;
      // More or fewer bytes than w*h*2: the resolution this log is read with is wrong.
      const std::string got =
          rc == Z_OK ? std::to_string(len) : "more than " + std::to_string(depth_bytes);
      VKL_CHECK(rc == Z_OK && len == depth_bytes)
          << what(index) << ": depth image does not match the camera " << k.width << "x"
          << k.height << " (" << got << " bytes instead of " << depth_bytes << "; camera from "
          << camera_.origin << ")";
    }
    f.depth = detail::depthToMetres(raw, camera_.model.depth_units_per_metre);

    const uint8_t* image = payload.data() + e.depth_size;
    if (e.image_size == 0) return f;  // a log without colour
    if (size_t(e.image_size) == pixels * 3) {
      f.color = ImageRgb8(k.width, k.height);
      std::memcpy(f.color.data.data(), image, pixels * 3);
      return f;
    }
    f.color = decodeJpeg(image, size_t(e.image_size), what(index));
    VKL_CHECK(f.color.width == k.width && f.color.height == k.height)
        << what(index) << ": colour image is " << f.color.width << "x" << f.color.height
        << " but the camera is " << k.width << "x" << k.height;
    if (bgr_jpeg_)
      swapRedBlue(f.color);
    else
      f.color_stored = {StoredImage::Codec::Jpeg, std::vector<uint8_t>(image, image + e.image_size)};
    return f;
  }

 private:
  struct Entry {
    uint64_t offset = 0;  // of the depth bytes
    int64_t timestamp_us = 0;
    int32_t depth_size = 0, image_size = 0;
  };

  std::string what(size_t index) const { return path_ + ": frame " + std::to_string(index); }

  void checkIndex(size_t index) const {
    VKL_CHECK(index < index_.size())
        << path_ << ": frame " << index << " out of range (" << index_.size() << " frames)";
  }

  void readAt(uint64_t offset, void* dst, size_t n) const {
    auto* p = static_cast<uint8_t*>(dst);
    while (n > 0) {
      const ssize_t got = ::pread(fd_.fd, p, n, off_t(offset));
      VKL_CHECK(got > 0) << path_ << ": read error at byte " << offset << ": "
                         << (got == 0 ? "unexpected end of file" : std::strerror(errno));
      p += got;
      n -= size_t(got);
      offset += uint64_t(got);
    }
  }

  // Closes the file also when the constructor throws.
  struct Fd {
    int fd;
    explicit Fd(int f) : fd(f) {}
    ~Fd() {
      if (fd >= 0) ::close(fd);
    }
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
  };

  std::string path_;
  Fd fd_;
  std::vector<Entry> index_;
  detail::ResolvedCamera camera_;
  bool bgr_jpeg_ = true;
};

}  // namespace

namespace detail {
std::unique_ptr<FrameSource> openKlg(const std::string& path, const LogOptions& options) {
  return std::make_unique<KlgSource>(path, options);
}
}  // namespace detail

KlgWriter::KlgWriter(std::string path, const CameraModel& camera, KlgWriterOptions options)
    : path_(std::move(path)), camera_(camera), options_(options) {
  camera_.depth_units_per_metre = 1000.0;  // ElasticFusion reads millimetres
  tmp_ = tempPathFor(path_);
  file_ = std::fopen(tmp_.c_str(), "wb");
  VKL_CHECK(file_) << path_ << ": cannot create '" << tmp_ << "': " << std::strerror(errno);
  const int32_t zero = 0;  // patched by close()
  if (std::fwrite(&zero, 4, 1, file_) != 1) {
    std::fclose(file_);
    file_ = nullptr;
    std::remove(tmp_.c_str());
    VKL_FAIL() << path_ << ": write failed: " << std::strerror(errno);
  }
}

KlgWriter::~KlgWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(tmp_.c_str());
  }
}

void KlgWriter::write(const Frame& frame) {
  VKL_CHECK(file_) << path_ << ": write after close";
  const Intrinsics& k = camera_.intrinsics;
  detail::checkDepthSize(path_ + ": frame " + std::to_string(frames_), frame.depth.width,
                 frame.depth.height, k);
  VKL_CHECK(frames_ < size_t(std::numeric_limits<int32_t>::max()))
      << path_ << ": too many frames for a klg file";
  const size_t pixels = frame.depth.pixels();

  std::vector<uint16_t> mm(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    const double d = double(frame.depth.data[i]) * 1000.0;
    // 0 = invalid; 65535 is read back as invalid, so beyond 65.534 m is invalid too.
    mm[i] = (std::isfinite(d) && d > 0 && d < 65534.5) ? uint16_t(std::lround(d)) : 0;
  }
  const size_t raw_bytes = pixels * 2;
  depth_buf_.resize(compressBound(uLong(raw_bytes)));
  uLongf depth_size = uLongf(depth_buf_.size());
  VKL_CHECK(compress2(depth_buf_.data(), &depth_size, reinterpret_cast<const Bytef*>(mm.data()),
                      uLong(raw_bytes), Z_BEST_SPEED) == Z_OK)
      << path_ << ": frame " << frames_ << ": zlib compression failed";
  const uint8_t* depth_data = depth_buf_.data();
  // A compressed size of exactly w*h*2 would be read as raw: store raw then (it is no larger).
  if (depth_size >= raw_bytes) {
    depth_data = reinterpret_cast<const uint8_t*>(mm.data());
    depth_size = uLongf(raw_bytes);
  }

  std::vector<uint8_t> encoded;
  const uint8_t* image_data = nullptr;
  size_t image_size = 0;
  if (!frame.color.empty()) {
    VKL_CHECK(frame.color.width == k.width && frame.color.height == k.height)
        << path_ << ": frame " << frames_ << ": colour image is " << frame.color.width << "x"
        << frame.color.height << " but the camera is " << k.width << "x" << k.height;
    if (options_.keep_jpeg && frame.color_stored.codec == StoredImage::Codec::Jpeg) {
      image_data = frame.color_stored.bytes.data();
      image_size = frame.color_stored.bytes.size();
    } else if (options_.keep_jpeg) {
      encoded = encodeJpeg(frame.color, options_.jpeg_quality);
    } else {
      ImageRgb8 swapped = frame.color;
      swapRedBlue(swapped);
      encoded = encodeJpeg(swapped, options_.jpeg_quality);
    }
    if (!encoded.empty()) {
      image_data = encoded.data();
      image_size = encoded.size();
    }
    // A JPEG of exactly w*h*3 bytes would be read as raw RGB: store raw RGB then.
    if (image_size == pixels * 3) image_data = frame.color.data.data();
  }

  // .klg stores int64 microseconds; llround of anything outside that range is undefined.
  VKL_CHECK(std::isfinite(frame.timestamp) && std::abs(frame.timestamp) < 9.2e12)
      << path_ << ": frame " << frames_ << ": timestamp " << frame.timestamp
      << " s does not fit .klg's 64-bit microseconds (fix the source log's timestamps)";
  const int64_t timestamp_us = std::llround(frame.timestamp * 1e6);
  const int32_t ds = int32_t(depth_size), is = int32_t(image_size);
  const bool ok = std::fwrite(&timestamp_us, 8, 1, file_) == 1 &&
                  std::fwrite(&ds, 4, 1, file_) == 1 && std::fwrite(&is, 4, 1, file_) == 1 &&
                  std::fwrite(depth_data, 1, depth_size, file_) == depth_size &&
                  (image_size == 0 || std::fwrite(image_data, 1, image_size, file_) == image_size);
  VKL_CHECK(ok) << path_ << ": frame " << frames_ << ": write failed: " << std::strerror(errno);
  ++frames_;
}

void KlgWriter::close() {
  VKL_CHECK(file_) << path_ << ": closed twice";
  const int32_t count = int32_t(frames_);
  const bool ok = std::fseek(file_, 0, SEEK_SET) == 0 && std::fwrite(&count, 4, 1, file_) == 1;
  std::FILE* file = std::exchange(file_, nullptr);
  commitTempFile(file, tmp_, path_, ok, errno);
  CameraFile cam = CameraFile::fromModel(camera_);
  cam.klg_jpeg_channels = options_.keep_jpeg ? "rgb" : "bgr";
  writeCameraFile(fs::path(path_).replace_extension(".yaml").string(), cam);
}

}  // namespace vklabel::io
