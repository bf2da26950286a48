#pragma once
// Helpers for the io tests: small logs built from the real data, and error-message checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <vector>

#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::test {

namespace fs = std::filesystem;

inline void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

inline std::vector<uint8_t> readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void writeBytes(const fs::path& path, const std::vector<uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// The real data is read in place: test logs link to it instead of copying it.
inline void linkTo(const fs::path& target, const fs::path& link) {
  fs::create_directories(link.parent_path());
  fs::create_symlink(target, link);
}

// A 3-frame TUM folder whose frames all show the one real TUM frame, with a ground truth.
inline fs::path makeTumLog(const fs::path& dir) {
  const fs::path src = dataPath("tum-single-frame");
  if (src.empty()) return {};
  const char* stamps[] = {"1305031102.175304", "1305031102.211214", "1305031102.243211"};
  const char* depth_stamps[] = {"1305031102.160407", "1305031102.226738", "1305031102.262886"};
  std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth maps\n";
  for (int i = 0; i < 3; ++i) {
    linkTo(src / "TUM_color.png", dir / "rgb" / (std::string(stamps[i]) + ".png"));
    linkTo(src / "TUM_depth.png", dir / "depth" / (std::string(depth_stamps[i]) + ".png"));
    rgb += std::string(stamps[i]) + " rgb/" + stamps[i] + ".png\n";
    depth += std::string(depth_stamps[i]) + " depth/" + depth_stamps[i] + ".png\n";
  }
  writeText(dir / "rgb.txt", rgb);
  writeText(dir / "depth.txt", depth);
  writeText(dir / "groundtruth.txt",
            "# timestamp tx ty tz qx qy qz qw\n"
            "1305031102.1758 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
            "1305031102.1858 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n");
  return dir;
}

// The real YCB-Video frame as a one-frame plain folder (K and scale from its meta.json).
inline fs::path makeYcbvFolder(const fs::path& dir, const std::string& camera_yaml =
                                                        "width: 640\nheight: 480\n"
                                                        "fx: 1066.778\nfy: 1067.487\n"
                                                        "cx: 312.9869\ncy: 241.3109\n"
                                                        "depth_units_per_metre: 10000\n") {
  const fs::path src = dataPath("ycbv-frames");
  if (src.empty()) return {};
  linkTo(src / "000001-color.png", dir / "color" / "000001.png");
  linkTo(src / "000001-depth.png", dir / "depth" / "000001.png");
  writeText(dir / "camera.yaml", camera_yaml);
  return dir;
}

// Runs `fn`, which must throw vklabel::Error with a one-line message containing every part.
inline void expectError(const std::function<void()>& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected a vklabel::Error";
  } catch (const vklabel::Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    for (const auto& p : parts)
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

}  // namespace vklabel::test
