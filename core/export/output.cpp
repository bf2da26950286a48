#include "core/export/output.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::exporters::detail {

namespace fs = std::filesystem;

namespace {

void dumpJson(const Json& v, int expand, int indent, std::string& out) {
  const bool container = v.is_object() || v.is_array();
  if (!container || expand <= 0 || v.empty()) {
    out += v.dump();
    return;
  }
  const std::string pad(size_t(indent + 2), ' ');
  out += v.is_object() ? "{\n" : "[\n";
  bool first = true;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!first) out += ",\n";
    first = false;
    out += pad;
    if (v.is_object()) out.append(Json(it.key()).dump()).append(": ");
    dumpJson(*it, expand - 1, indent + 2, out);
  }
  out.append("\n").append(size_t(indent), ' ').append(v.is_object() ? "}" : "]");
}

}  // namespace

void writeJson(const std::string& path, const Json& value, int expand) {
  std::string text;
  dumpJson(value, expand, 0, text);
  text += "\n";
  writeText(path, text);
}

Json readJson(const std::string& path) {
  std::ifstream in(path);
  VKL_CHECK(in) << path << ": cannot open";
  try {
    return Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    VKL_FAIL() << path << ": invalid JSON: " << e.what();
  }
}

void writeText(const std::string& path, const std::string& text) {
  const StageTimer timer(nullptr, ExportTimes::kWrites);
  io::writeFileAtomic(path, text.data(), text.size());
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  const StageTimer timer(nullptr, ExportTimes::kWrites);
  io::writeFileAtomic(path, bytes.data(), bytes.size());
}

FrameRecords::FrameRecords(const std::string& format_dir) : dir_((fs::path(format_dir) / ".frames").string()) {}

std::string FrameRecords::path(int index) const { return (fs::path(dir_) / (padded(index, 6) + ".json")).string(); }

void FrameRecords::write(int index, const Json& record) const { writeJson(path(index), record, 1); }

std::vector<std::pair<int, Json>> FrameRecords::readAll() const {
  std::vector<std::pair<int, Json>> out;
  if (!fs::is_directory(dir_)) return out;
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    int index = 0;
    const auto r = std::from_chars(name.data(), name.data() + name.size(), index);
    // Only NNNNNN.json: temporary files of a killed writer and the fingerprint are skipped.
    if (r.ec != std::errc() || std::string(r.ptr) != ".json") continue;
    out.emplace_back(index, readJson(e.path().string()));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

void prepareFormatDir(const std::string& dir, const std::string& fingerprint) {
  const fs::path marker = fs::path(dir) / ".frames" / "inputs";
  if (fs::exists(marker)) {
    std::ifstream in(marker);
    std::string old;
    std::getline(in, old);
    // Only a folder we wrote (it has the marker) is ever emptied.
    if (old != fingerprint) fs::remove_all(dir);
  }
  // Temporary files of a killed run (io::writeFileAtomic's "<file>.tmp-<pid>") are never complete.
  if (fs::is_directory(dir)) {
    std::vector<fs::path> stale;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string().find(".tmp-") != std::string::npos)
        stale.push_back(e.path());
    for (const auto& p : stale) fs::remove(p);
  }
  fs::create_directories(marker.parent_path());
  writeText(marker.string(), fingerprint + "\n");
}

Eigen::Quaterniond canonicalQuaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

Json rowMajor(const Eigen::Matrix3d& R) {
  Json a = Json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.push_back(R(r, c));
  return a;
}

Json millimetres(const Eigen::Vector3d& t_m) {
  return Json::array({t_m.x() * 1000.0, t_m.y() * 1000.0, t_m.z() * 1000.0});
}

void writeColorPng(const std::string& path, const ExportFrame& f) {
  if (f.color_png) return writeBytes(path, f.color_png->bytes());
  std::vector<uint8_t> png;
  {
    const StageTimer timer(nullptr, ExportTimes::kColorPng);
    png = io::encodePngRgb8(f.frame->color);
  }
  writeBytes(path, png);
}

void writeDepthPng(const std::string& path, const Frame& frame, double units_per_metre) {
  if (frame.depth_stored.codec == StoredImage::Codec::Png && frame.depth_stored_units_per_metre == units_per_metre)
    return writeBytes(path, frame.depth_stored.bytes);  // the same samples: round(d * units) is the stored value
  const StageTimer timer(nullptr, ExportTimes::kDepthPng);
  const ImageF32& depth_m = frame.depth;
  thread_local std::vector<uint8_t> png;  // reused: no allocation per image
  const size_t w = size_t(depth_m.width);
  io::encodePngU16(depth_m.width, depth_m.height, io::PngContent::Photo, [&](int y, uint16_t* row) {
    const float* d = depth_m.row(y);
    for (size_t x = 0; x < w; ++x) {
      const double v = std::round(double(d[x]) * units_per_metre);
      row[x] = v > 0 && v < 65535.0 ? uint16_t(v) : 0;  // 65535 reads back as "no reading" (docs/formats.md)
    }
  }, png);
  writeBytes(path, png);
}

void writeMaskPng(const std::string& path, const BitMask& mask) {
  const StageTimer timer(nullptr, ExportTimes::kMaskPng);
  // 8 bits to 8 bytes of 0/255 in one step; a zero word (most of a mask) is one store.
  static const std::array<uint64_t, 256> kBytes = [] {
    std::array<uint64_t, 256> t{};
    for (int b = 0; b < 256; ++b)
      for (int i = 0; i < 8; ++i)
        if (b >> i & 1) t[size_t(b)] |= uint64_t(0xff) << (8 * i);  // little-endian: pixel i is byte i
    return t;
  }();
  static_assert(std::endian::native == std::endian::little);
  thread_local std::vector<uint8_t> png, row_bytes;
  row_bytes.resize(size_t(mask.words_per_row) * 32);
  io::encodePngGray8(mask.width, mask.height, io::PngContent::Runs, [&](int y, uint8_t* row) {
    const uint32_t* words = mask.row(y);
    uint8_t* out = row_bytes.data();
    for (uint32_t k = 0; k < mask.words_per_row; ++k, out += 32) {
      const uint32_t w = words[k];
      if (!w) {
        std::memset(out, 0, 32);
        continue;
      }
      for (int b = 0; b < 4; ++b) std::memcpy(out + 8 * b, &kBytes[w >> (8 * b) & 0xffu], 8);
    }
    std::memcpy(row, row_bytes.data(), size_t(mask.width));
  }, png);
  writeBytes(path, png);
}

std::string padded(int value, int digits) {
  std::string s = std::to_string(value);
  return s.size() < size_t(digits) ? std::string(size_t(digits) - s.size(), '0') + s : s;
}

}  // namespace vklabel::exporters::detail
