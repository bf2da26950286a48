#include "core/io/frame_source.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/io/detail/sources.h"
#include "core/io/image_io.h"
#include "core/io/text_parse.h"
#include "core/types/error.h"

namespace vklabel::io {

namespace fs = std::filesystem;

const char* formatName(LogFormat f) {
  switch (f) {
    case LogFormat::Tum: return "TUM RGB-D";
    case LogFormat::SevenScenes: return "7-Scenes";
    case LogFormat::Redwood: return "Open3D/Redwood";
    case LogFormat::Klg: return "ElasticFusion klg";
    case LogFormat::Folder: return "plain folder";
  }
  return "unknown";
}

namespace {

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool isDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool hasSevenScenesFrames(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("frame-") && name.ends_with(".depth.png")) return true;
  }
  return false;
}

}  // namespace

LogFormat detectLogFormat(const std::string& path, const LogOptions& options) {
  const fs::path p(path);
  std::error_code ec;
  VKL_CHECK(fs::exists(p, ec)) << path << ": no such file or folder";
  if (!isDir(p)) {
    VKL_CHECK(p.extension() == ".klg")
        << path << ": not a recognised RGB-D log (expected a .klg file or a log folder)";
    return LogFormat::Klg;
  }
  // A folder with half of one format's markers is refused rather than read as another format
  // with that format's defaults (a TUM folder without rgb.txt would be Redwood at 1000 units/m:
  // depth 5x too far).
  const bool tum_rgb = isFile(p / "rgb.txt"), tum_depth = isFile(p / "depth.txt");
  if (tum_rgb && tum_depth) return LogFormat::Tum;
  VKL_CHECK(!tum_rgb && !tum_depth) << path << ": a TUM folder needs rgb.txt and depth.txt; it has "
                                    << (tum_rgb ? "rgb.txt" : "depth.txt") << " but no "
                                    << (tum_rgb ? "depth.txt" : "rgb.txt")
                                    << " (restore it from the sequence's archive)";
  if (hasSevenScenesFrames(p)) return LogFormat::SevenScenes;
  const bool has_depth = isDir(p / "depth");
  const bool has_color = isDir(p / "color") || isDir(p / "rgb") || isDir(p / "image");
  if (has_depth && (isFile(p / "camera.yaml") || isFile(p / "camera.json") || !options.camera_file.empty()))
    return LogFormat::Folder;
  VKL_CHECK(!(has_depth && isFile(p / "timestamps.txt")))
      << path << ": a plain folder (depth/ and timestamps.txt, as `vklabel convert` writes) needs its camera.yaml"
      << " or camera.json; it has none. Put the camera file back or pass --camera FILE";
  if (has_depth && has_color) return LogFormat::Redwood;
  VKL_FAIL() << path
             << ": not a recognised RGB-D log folder (expected rgb.txt + depth.txt (TUM), "
                "frame-NNNNNN.depth.png (7-Scenes), color/ + depth/ (Open3D/Redwood), or "
                "camera.yaml + depth/ (plain folder))";
}

std::unique_ptr<FrameSource> openLog(const std::string& path, const LogOptions& options) {
  const LogFormat format = detectLogFormat(path, options);
  switch (format) {
    case LogFormat::Tum: return detail::openTum(path, options);
    case LogFormat::SevenScenes: return detail::openSevenScenes(path, options);
    case LogFormat::Redwood:
    case LogFormat::Folder: return detail::openImageFolder(path, format, options);
    case LogFormat::Klg: return detail::openKlg(path, options);
  }
  VKL_FAIL() << path << ": unsupported log format";
}

namespace detail {

ResolvedCamera resolveCamera(const std::string& log, const CameraModel& defaults,
                             const std::string& default_origin,
                             const std::vector<std::string>& candidates,
                             const LogOptions& options) {
  ResolvedCamera r{defaults, default_origin, std::nullopt, {}};
  std::string file;
  if (!options.camera_file.empty()) {
    file = options.camera_file;
  } else {
    for (const std::string& c : candidates)
      if (isFile(c)) {
        file = c;
        break;
      }
  }
  if (!file.empty()) {
    r.file = readCameraFile(file);
    r.file_path = file;
    r.model = r.file->toModel(defaults);
    r.origin = options.camera_file.empty() ? fs::path(file).filename().string() : file;
  }
  std::string overridden;
  auto apply = [&](const auto& opt, auto& field, const char* name) {
    if (!opt) return;
    field = *opt;
    overridden += overridden.empty() ? name : std::string(", ") + name;
  };
  Intrinsics& k = r.model.intrinsics;
  apply(options.width, k.width, "width");
  apply(options.height, k.height, "height");
  apply(options.fx, k.fx, "fx");
  apply(options.fy, k.fy, "fy");
  apply(options.cx, k.cx, "cx");
  apply(options.cy, k.cy, "cy");
  apply(options.depth_units_per_metre, r.model.depth_units_per_metre, "depth scale");
  apply(options.fps, r.model.fps, "fps");
  if (!overridden.empty()) r.origin += "; command line: " + overridden;
  if (file.empty() && !(options.fx && options.fy && options.cx && options.cy)) {
    std::string looked_for;
    for (const std::string& c : candidates) looked_for += (looked_for.empty() ? "" : ", ") + fs::path(c).filename().string();
    std::ostringstream w;
    w << log << ": no camera file (looked for " << looked_for << "): using the " << r.origin << ": " << k.width
      << "x" << k.height << " fx=" << k.fx << " fy=" << k.fy << " cx=" << k.cx << " cy=" << k.cy << ", "
      << r.model.depth_units_per_metre << " depth units per metre; if this is not the sensor's calibration, write "
      << (candidates.empty() ? std::string("a camera file") : candidates.front())
      << " (docs/formats.md) or pass --camera FILE";
    r.warning = w.str();
  }
  VKL_CHECK(k.width > 0 && k.height > 0 && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) &&
            std::isfinite(k.cy))
      << log << ": invalid camera (" << r.origin << "): " << k.width << "x" << k.height
      << " fx=" << k.fx << " fy=" << k.fy;
  VKL_CHECK(r.model.depth_units_per_metre >= 1 && r.model.fps > 0)
      << log << ": invalid camera (" << r.origin
      << "): depth scale must be >= 1 unit per metre and fps > 0, got "
      << r.model.depth_units_per_metre << " and " << r.model.fps;
  return r;
}

ImageF32 depthToMetres(const ImageU16& raw, double units_per_metre, bool* saw_max) {
  ImageF32 out(raw.width, raw.height);
  bool max = false;
  for (size_t i = 0; i < raw.data.size(); ++i) {
    const uint16_t v = raw.data[i];
    max |= v == 65535;
    out.data[i] = (v == 0 || v == 65535) ? 0.0f : float(double(v) / units_per_metre);
  }
  if (saw_max) *saw_max = max;
  return out;
}

void checkDepthSize(const std::string& what, int width, int height, const Intrinsics& camera) {
  VKL_CHECK(width == camera.width && height == camera.height)
      << what << ": depth image is " << width << "x" << height << " but the camera is "
      << camera.width << "x" << camera.height;
}

ImageListSource::ImageListSource(LogFormat format, std::string path, std::vector<ImagePair> frames,
                                 ResolvedCamera camera, std::optional<Trajectory> ground_truth)
    : format_(format),
      path_(std::move(path)),
      frames_(std::move(frames)),
      camera_(std::move(camera)),
      ground_truth_(std::move(ground_truth)) {}

double ImageListSource::timestamp(size_t index) const {
  VKL_CHECK(index < frames_.size())
      << path_ << ": frame " << index << " out of range (" << frames_.size() << " frames)";
  return frames_[index].timestamp;
}

Frame ImageListSource::read(size_t index) {
  VKL_CHECK(index < frames_.size())
      << path_ << ": frame " << index << " out of range (" << frames_.size() << " frames)";
  const ImagePair& p = frames_[index];
  Frame f;
  f.index = int(index);
  f.timestamp = p.timestamp;
  f.intrinsics = camera_.model.intrinsics;
  const ImageU16 raw = readPngU16(p.depth, &f.depth_stored);
  checkDepthSize(p.depth, raw.width, raw.height, f.intrinsics);
  bool saw_max = false;
  f.depth = depthToMetres(raw, camera_.model.depth_units_per_metre, &saw_max);
  if (!saw_max)
    f.depth_stored_units_per_metre = camera_.model.depth_units_per_metre;
  else
    f.depth_stored = {};  // a copy would keep 65535 where a writer puts 0
  if (!p.color.empty()) {
    f.color = readColorImage(p.color, &f.color_stored);
    VKL_CHECK(f.color.width == raw.width && f.color.height == raw.height)
        << p.color << ": colour image is " << f.color.width << "x" << f.color.height
        << " but the depth image is " << raw.width << "x" << raw.height;
  }
  return f;
}

void forEachListLine(const std::string& path,
                     const std::function<void(const std::vector<std::string>&, int, const std::string&)>& fn) {
  std::ifstream in(path);
  VKL_CHECK(in) << path << ": cannot open";
  std::string line;
  for (int lineno = 1; std::getline(in, line); ++lineno) {
    const auto tokens = splitWhitespace(stripComment(line));
    if (!tokens.empty()) fn(tokens, lineno, line);
  }
}

std::vector<double> readTimestampList(const std::string& path) {
  std::vector<double> out;
  forEachListLine(path, [&](const std::vector<std::string>& tokens, int lineno, const std::string& line) {
    const auto t = tokens.size() == 1 ? parseDouble(tokens[0]) : std::nullopt;
    VKL_CHECK(t && std::isfinite(*t))
        << path << ":" << lineno << ": expected one timestamp in seconds, got '" << trim(line) << "'";
    out.push_back(*t);
  });
  return out;
}

}  // namespace detail
}  // namespace vklabel::io
