#pragma once
#include <filesystem>
#include <string>

#include "core/types/intrinsics.h"

namespace vklabel::test {

// The real test data (../shared/data): $VKLABEL_DATA overrides the default.
std::filesystem::path dataDir();
// A data path, or empty when it is missing (a failure under $CI, where the data must be there).
std::filesystem::path dataPath(const std::string& relative);
// The one reason a test gives when it skips for missing data: the full path looked for and the fix,
// "needs test data /abs/shared/data/ycb-models (set VKLABEL_DATA to the shared data folder; see
// its README.md)".
std::string missingDataReason(const std::string& relative);
// A fresh, empty folder under the build tree for this test's outputs.
std::filesystem::path freshOutputDir(const std::string& name);
// The vklabel executable, for CLI tests.
std::string vklabelBinary();
// The Vulkan device the tests run on: $VKLABEL_TEST_DEVICE, default "llvmpipe" (lavapipe, as in CI).
std::string testDevice();
// `vklabel --device '<testDevice()>'`: CLI tests' commands on the device of the test's own contexts.
std::string vklabelOnTestDevice();
// Runs `vklabelOnTestDevice() ARGS`: its exit status into *rc, stdout and stderr returned.
std::string runVklabel(const std::string& args, int* rc);
// Runs a shell command, returns its exit status and captures stdout+stderr into *output.
int runCommand(const std::string& command, std::string* output);

// A pinhole camera with square pixels and the principal point at the image centre.
inline Intrinsics centredCamera(int width, int height, double f) {
  Intrinsics K;
  K.width = width;
  K.height = height;
  K.fx = K.fy = f;
  K.cx = 0.5 * (width - 1);
  K.cy = 0.5 * (height - 1);
  return K;
}

}  // namespace vklabel::test

// In a test body or a fixture's SetUp: declares `const std::filesystem::path var` (dataPath) and
// skips the test with missingDataReason when it is missing. Several in a row skip on the first
// missing one. Where a macro does not fit (a helper that returns the data, a fixture member):
//   if (log_.empty()) GTEST_SKIP() << test::missingDataReason("7scenes-redkitchen-seq01");
#define VKLABEL_REQUIRE_DATA(var, relative)                              \
  const std::filesystem::path var = ::vklabel::test::dataPath(relative); \
  if (var.empty()) GTEST_SKIP() << ::vklabel::test::missingDataReason(relative)
