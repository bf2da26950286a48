// The window's presenters under Xvfb on the test device (present_check.cpp shows a frame of
// known colours and reads the window back from the X server): the swapchain and the X11 copy
// both put exactly the frame on screen; `auto` copies on Xvfb, which has neither DRI3 nor
// NV-GLX; a display the copy cannot serve is refused with the fix.
#include <gtest/gtest.h>

#include <string>

#include "tests/gui/golden_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

std::string runCheck(const std::string& mode, const std::string& screen, int* rc) {
  const std::string xvfb = test::xvfbRun();
  std::string out;
  *rc = test::runCommand(xvfb + " -a -s \"-screen 0 " + screen + "\" " + VKLABEL_PRESENT_CHECK + " " + mode, &out);
  return out;
}

class PresentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test::xvfbRun().empty()) return;
    if (const char* ci = std::getenv("CI"); ci && *ci) FAIL() << "CI needs xvfb-run (Debian packages xvfb, xauth)";
    GTEST_SKIP() << "needs xvfb-run (Debian packages xvfb, xauth)";
  }
};

TEST_F(PresentTest, CopyShowsTheFrame) {
  int rc = 0;
  const std::string out = runCheck("copy", "640x480x24", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("present: copy"), std::string::npos) << out;
  EXPECT_NE(out.find("0 of 76800 pixels differ"), std::string::npos) << out;
}

TEST_F(PresentTest, SwapchainShowsTheFrame) {
  int rc = 0;
  const std::string out = runCheck("swapchain", "640x480x24", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("present: swapchain"), std::string::npos) << out;
  EXPECT_NE(out.find("0 of 76800 pixels differ"), std::string::npos) << out;
}

TEST_F(PresentTest, AutoCopiesOnXvfb) {
  int rc = 0;
  const std::string out = runCheck("auto", "640x480x24", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("present: copy"), std::string::npos) << out;
  EXPECT_NE(out.find("frames are copied to it"), std::string::npos) << out;
}

TEST_F(PresentTest, CopyRefusesADisplayItCannotServe) {
  int rc = 0;
  const std::string out = runCheck("copy", "640x480x16", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("needs a 24-bit TrueColor X display; this one has depth 16 (for Xvfb: -screen 0 1280x800x24)"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace vklabel
