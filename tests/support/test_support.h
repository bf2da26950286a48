#pragma once
#include <filesystem>
#include <string>

#include "core/types/intrinsics.h"

namespace vklabel::test {

// The real test data (../shared/data): $VKLABEL_DATA overrides the default.
std::filesystem::path dataDir();
// A data path; the test is skipped (GTEST_SKIP with the reason) by the caller when missing:
//   auto p = dataPath("tum-trajectories/x.txt"); if (p.empty()) GTEST_SKIP() << "...";
std::filesystem::path dataPath(const std::string& relative);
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
