#pragma once
// Golden screenshots of the GUI tests (tests/gui/golden/) and the Xvfb they run under.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/io/image_io.h"
#include "core/types/image.h"
#include "tests/support/test_support.h"

namespace vklabel::test {

// At most `max_bad_fraction` of the pixels may differ by more than `tolerance` in a channel.
inline void expectGolden(const ImageRgb8& actual, const std::string& name, int tolerance, double max_bad_fraction) {
  const std::filesystem::path golden = std::filesystem::path(VKLABEL_SOURCE_DIR) / "tests" / "gui" / "golden" / (name + ".png");
  if (std::getenv("VKLABEL_UPDATE_GOLDEN")) {
    io::writePngRgb8(golden.string(), actual);
    std::printf("updated %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(std::filesystem::exists(golden)) << golden << " missing: run with VKLABEL_UPDATE_GOLDEN=1 to create it";
  const ImageRgb8 expected = io::readPngRgb8(golden.string());
  ASSERT_EQ(expected.width, actual.width) << name;
  ASSERT_EQ(expected.height, actual.height) << name;
  ImageRgb8 diff(actual.width, actual.height, 0);
  size_t bad = 0;
  for (size_t i = 0; i < actual.pixels(); ++i) {
    int worst = 0;
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(int(actual.data[i * 3 + c]) - int(expected.data[i * 3 + c])));
    const bool off = worst > tolerance;
    bad += off;
    diff.data[i * 3] = off ? 255 : uint8_t(expected.data[i * 3] / 4);
    diff.data[i * 3 + 1] = uint8_t(expected.data[i * 3 + 1] / 4);
    diff.data[i * 3 + 2] = uint8_t(expected.data[i * 3 + 2] / 4);
  }
  std::printf("golden %s: %zu of %zu pixels off by more than %d\n", name.c_str(), bad, actual.pixels(), tolerance);
  if (double(bad) > max_bad_fraction * double(actual.pixels())) {
    const std::filesystem::path out = test::freshOutputDir("golden-gui-" + name);
    io::writePngRgb8((out / ("actual-" + name + ".png")).string(), actual);
    io::writePngRgb8((out / ("diff-" + name + ".png")).string(), diff);
    ADD_FAILURE() << name << ": " << bad << " pixels differ by more than " << tolerance << "; actual and diff in " << out;
  }
}

inline std::string xvfbRun() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"})
    if (std::filesystem::exists(std::filesystem::path(dir) / "xvfb-run")) return std::string(dir) + "/xvfb-run";
  return {};
}

}  // namespace vklabel::test
