#pragma once
// Helpers shared by the export tests: the tiny synthetic scene, PNG header checks, file maps.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "core/synth/synth.h"

namespace vklabel::test {

namespace fs = std::filesystem;

// 3 YCB objects, 5 frames at 160x120 with the sensor noise model on (dropouts exercise
// px_count_valid and visibility against missing depth).
inline synth::SynthConfig tinySceneConfig(const fs::path& models) {
  synth::SynthConfig c;
  c.models_dir = models.string();
  c.objects = {"003_cracker_box", "005_tomato_soup_can", "025_mug"};
  c.frames = 5;
  c.intrinsics.width = 160;
  c.intrinsics.height = 120;
  c.intrinsics.fx = c.intrinsics.fy = 131.25;
  c.intrinsics.cx = 79.5;
  c.intrinsics.cy = 59.5;
  c.seed = 3;
  return c;
}

// Bit depth and colour type from a PNG's IHDR (colour type 0 = grey, 2 = RGB).
struct PngType {
  int bit_depth = 0, color_type = -1;
  bool operator==(const PngType& o) const { return bit_depth == o.bit_depth && color_type == o.color_type; }
};
inline PngType pngType(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  char h[26] = {};
  in.read(h, sizeof(h));
  if (!in || std::string(h + 1, 3) != "PNG") return {};
  return {int(uint8_t(h[24])), int(uint8_t(h[25]))};
}
inline std::ostream& operator<<(std::ostream& os, const PngType& t) {
  return os << "(bit depth " << t.bit_depth << ", colour type " << t.color_type << ")";
}

inline nlohmann::json readJsonFile(const fs::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  return nlohmann::json::parse(in);
}

inline std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Every regular file under `dir` (relative path -> last write time).
inline std::map<std::string, fs::file_time_type> fileTimes(const fs::path& dir) {
  std::map<std::string, fs::file_time_type> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = e.last_write_time();
  return out;
}

}  // namespace vklabel::test
