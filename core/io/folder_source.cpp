// Open3D/Redwood folder and plain folder: color/ (or rgb/, image/) + depth/, images paired by
// sorted file name. They differ only in their defaults: Open3D/Redwood falls back to the
// PrimeSense camera in millimetres; a plain folder must state its camera and depth scale.
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/io/camera_file.h"
#include "core/io/detail/sources.h"
#include "core/io/files.h"
#include "core/io/folder_writer.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/types/error.h"

namespace vklabel::io::detail {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> listImages(const fs::path& dir, std::initializer_list<const char*> exts) {
  std::vector<std::string> out;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  VKL_CHECK(!ec) << dir.string() << ": cannot list: " << ec.message();
  for (const auto& e : it) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const char* x : exts)
      if (ext == x) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

std::unique_ptr<FrameSource> openImageFolder(const std::string& folder, LogFormat format,
                                             const LogOptions& options) {
  const fs::path dir(folder);
  fs::path color_dir;
  for (const char* name : {"color", "rgb", "image"})
    if (fs::is_directory(dir / name)) {
      color_dir = dir / name;
      break;
    }
  VKL_CHECK(fs::is_directory(dir / "depth")) << folder << ": no depth/ folder";
  const auto depth = listImages(dir / "depth", {".png"});
  VKL_CHECK(!depth.empty()) << (dir / "depth").string() << ": no .png depth images";
  std::vector<std::string> color;
  if (!color_dir.empty()) {
    color = listImages(color_dir, {".png", ".jpg", ".jpeg"});
    VKL_CHECK(color.size() == depth.size())
        << folder << ": " << color.size() << " colour images in " << color_dir.filename().string()
        << "/ but " << depth.size() << " depth images in depth/ (they are paired by sorted name)";
  }

  const bool plain = format == LogFormat::Folder;
  // Open3D's PinholeCameraIntrinsicParameters.PrimeSenseDefault.
  CameraModel defaults;
  defaults.intrinsics = Intrinsics{640, 480, 525.0, 525.0, 319.5, 239.5};
  defaults.depth_units_per_metre = 1000.0;
  defaults.fps = 30.0;
  ResolvedCamera camera = resolveCamera(
      folder, defaults, "format default (Open3D PrimeSense)",
      {(dir / "camera.yaml").string(), (dir / "camera.json").string(),
       (dir / "camera_primesense.json").string(), (dir / "camera_intrinsic.json").string()},
      options);
  if (plain) {
    // No format default can be right for an arbitrary sensor: make the file say it.
    VKL_CHECK(camera.file) << folder << ": a plain folder needs camera.yaml or camera.json";
    VKL_CHECK(camera.file->depth_units_per_metre || options.depth_units_per_metre)
        << camera.file_path
        << ": missing key 'depth_units_per_metre' (required for a plain folder)";
  }

  std::vector<double> stamps;
  const fs::path stamps_file = dir / "timestamps.txt";
  if (fs::exists(stamps_file)) {
    stamps = readTimestampList(stamps_file.string());
    VKL_CHECK(stamps.size() == depth.size())
        << stamps_file.string() << ": " << stamps.size() << " timestamps for " << depth.size()
        << " frames";
  }
  std::vector<ImagePair> frames(depth.size());
  for (size_t i = 0; i < depth.size(); ++i)
    frames[i] = {stamps.empty() ? double(i) / camera.model.fps : stamps[i], depth[i],
                 color.empty() ? std::string() : color[i]};

  std::optional<Trajectory> gt;
  if (const fs::path g = dir / "groundtruth.txt"; fs::exists(g)) {
    gt = readTumTrajectory(g.string());
  } else if (const fs::path log = dir / "trajectory.log"; fs::exists(log)) {
    gt = readRedwoodLog(log.string(), camera.model.fps);
    // A .log has no times: pose k belongs to frame k, so it takes that frame's timestamp.
    if (!stamps.empty() && gt->size() == frames.size())
      for (size_t k = 0; k < frames.size(); ++k) gt->poses[k].timestamp = frames[k].timestamp;
  }
  return std::make_unique<ImageListSource>(format, folder, std::move(frames), std::move(camera),
                                           std::move(gt));
}

}  // namespace vklabel::io::detail

namespace vklabel::io {

FolderWriter::FolderWriter(std::string folder, const CameraModel& camera)
    : folder_(std::move(folder)), tmp_(folder_ + ".tmp-" + std::to_string(::getpid())),
      camera_(camera) {
  namespace fs = std::filesystem;
  std::error_code ec;
  VKL_CHECK(!fs::exists(folder_, ec) ||
            (fs::is_directory(folder_, ec) && fs::is_empty(folder_, ec)))
      << folder_ << ": exists and is not an empty folder (refusing to mix logs)";
  fs::remove_all(tmp_, ec);
  fs::create_directories(fs::path(tmp_) / "depth", ec);
  VKL_CHECK(!ec) << folder_ << ": cannot create '" << tmp_ << "': " << ec.message();
}

FolderWriter::~FolderWriter() {
  std::error_code ec;
  if (!closed_) std::filesystem::remove_all(tmp_, ec);
}

void FolderWriter::write(const Frame& frame) {
  namespace fs = std::filesystem;
  VKL_CHECK(!closed_) << folder_ << ": write after close";
  const Intrinsics& k = camera_.intrinsics;
  char name[32];
  std::snprintf(name, sizeof name, "%06zu", timestamps_.size());
  const fs::path dir(tmp_);
  detail::checkDepthSize(folder_ + ": frame " + std::to_string(timestamps_.size()),
                         frame.depth.width, frame.depth.height, k);
  ImageU16 raw(frame.depth.width, frame.depth.height);
  for (size_t i = 0; i < raw.data.size(); ++i) {
    const double v = double(frame.depth.data[i]) * camera_.depth_units_per_metre;
    // 65535 reads back as invalid, like 0.
    raw.data[i] = (std::isfinite(v) && v > 0 && v < 65534.5) ? uint16_t(std::lround(v)) : 0;
  }
  writePngU16((dir / "depth" / name).string() + ".png", raw);
  if (!frame.color.empty()) {
    fs::create_directories(dir / "color");
    const StoredImage& stored = frame.color_stored;
    if (stored.codec != StoredImage::Codec::None) {
      const char* ext = stored.codec == StoredImage::Codec::Jpeg ? ".jpg" : ".png";
      writeFileAtomic((dir / "color" / name).string() + ext, stored.bytes.data(), stored.bytes.size());
    } else {
      writePngRgb8((dir / "color" / name).string() + ".png", frame.color);
    }
  }
  timestamps_.push_back(frame.timestamp);
}

void FolderWriter::close() {
  namespace fs = std::filesystem;
  VKL_CHECK(!closed_) << folder_ << ": closed twice";
  const fs::path dir(tmp_);
  std::string text = "# seconds, one line per frame (depth/NNNNNN.png)\n";
  for (double t : timestamps_) {
    char buf[64];
    text.append(buf, std::to_chars(buf, buf + sizeof buf, t).ptr);  // exact round trip
    text += '\n';
  }
  writeFileAtomic((dir / "timestamps.txt").string(), text.data(), text.size());
  if (!ground_truth_.empty()) writeTumTrajectory((dir / "groundtruth.txt").string(), ground_truth_);
  writeCameraFile((dir / "camera.yaml").string(), CameraFile::fromModel(camera_));
  // rename(2) replaces an empty folder, so an existing empty OUT is fine.
  std::error_code ec;
  fs::rename(tmp_, folder_, ec);
  VKL_CHECK(!ec) << folder_ << ": cannot rename from '" << tmp_ << "': " << ec.message();
  closed_ = true;
}

}  // namespace vklabel::io
