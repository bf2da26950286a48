// OpenNI2 input on the real OpenNI2 library without hardware: the virtual sensor driver
// (virtual_sensor_driver.cpp) streams 7-Scenes frames at their timestamps. Through it: the device
// is listed, streamed with its intrinsics and timestamps, recorded to .klg and .oni, the .oni plays
// back through OpenNI's file driver with identical frames, and a disconnect mid-stream leaves a
// closed, readable recording and one message.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/capture/openni2_stream.h"
#include "core/io/files.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "tests/support/test_support.h"

namespace vklabel::capture {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUri = "vklabel-virtual://sensor";
constexpr int kFrames = 8;

class VirtualSensor : public ::testing::Test {
 protected:
  void SetUp() override {
    VKLABEL_REQUIRE_DATA(kitchen, "7scenes-redkitchen-seq01");
    log_ = kitchen;
    ::setenv("VKLABEL_VSENSOR_LOG", log_.c_str(), 1);
    ::setenv("VKLABEL_VSENSOR_FRAMES", std::to_string(kFrames).c_str(), 1);
    ::unsetenv("VKLABEL_VSENSOR_DISCONNECT_AFTER");
    ::unsetenv("VKLABEL_VSENSOR_DROP_EVERY");
    source_ = io::openLog(log_.string());
  }

  // Runs vklabel with the virtual sensor's OpenNI2 folder; `env` adds settings.
  int vklabel(const std::string& args, std::string* output, const std::string& env = "",
              int frames = kFrames) {
    return test::runCommand("LD_LIBRARY_PATH=" VKLABEL_TEST_OPENNI2_DIR " VKLABEL_VSENSOR_LOG='" +
                                log_.string() + "' VKLABEL_VSENSOR_FRAMES=" +
                                std::to_string(frames) + " " + env + " " +
                                test::vklabelBinary() + " " + args,
                            output);
  }

  // Records `frames` frames to a .klg while the sensor streams them; the recording must equal
  // the source (the log, looped where `frames` is longer): depth bit-identical, the device's
  // timestamps, 7-Scenes' intrinsics.
  void recordKlgAndCompare(const std::string& name, int frames) {
    const fs::path out = test::freshOutputDir(name) / "rec.klg";
    std::string text;
    ASSERT_EQ(vklabel("record first " + out.string() + " --frames " + std::to_string(frames), &text,
                      "", frames), 0) << text;
    EXPECT_NE(text.find(std::to_string(frames) + " frames written"), std::string::npos) << text;
    EXPECT_NE(text.find("0 dropped (disk), 0 lost (device)"), std::string::npos) << text;
    auto rec = io::openLog(out.string());
    ASSERT_EQ(rec->size(), size_t(frames));
    EXPECT_NEAR(rec->camera().intrinsics.fx, 585.0, 1e-3);
    const size_t n = source_->size();
    for (size_t i = 0; i < rec->size(); ++i) {
      const Frame f = rec->read(i);
      ASSERT_EQ(depthMm(f).data, sourceDepthMm(i % n).data) << "frame " << i;
      EXPECT_NEAR(f.timestamp, i / 30.0, 1e-6);
    }
  }

  // `vklabel scan first`: the sensor fused live until Ctrl-C (after `seconds`), every frame it
  // delivered from the start of fusion recorded to SCENE/log.klg without a gap (skipped ones too),
  // the scene complete and its log the recording, at least `min_frames` of them.
  void scanAndCompare(const std::string& name, int seconds, size_t min_frames) {
    const fs::path scene = test::freshOutputDir(name) / "scene";
    std::string text;
    // The device streams (looping the log) until the scan is interrupted.
    const int rc = test::runCommand("LD_LIBRARY_PATH=" VKLABEL_TEST_OPENNI2_DIR " VKLABEL_VSENSOR_LOG='" + log_.string() +
                                        "' VKLABEL_VSENSOR_FRAMES=100000 timeout --preserve-status -s INT " +
                                        std::to_string(seconds) + " " + test::vklabelOnTestDevice() + " scan first -o " +
                                        scene.string() + " --headless --downsample 4",
                                    &text);
    ASSERT_EQ(rc, 0) << text;
    auto rec = io::openLog((scene / "log.klg").string());
    ASSERT_GE(rec->size(), min_frames) << text;
    EXPECT_NE(text.find("recorded " + std::to_string(rec->size()) + " frames"), std::string::npos) << text;
    for (size_t i = 0; i < rec->size(); ++i) {
      const double t = rec->timestamp(i);
      if (i > 0) {
        EXPECT_NEAR(t - rec->timestamp(i - 1), 1.0 / 30.0, 1e-4) << "a gap at recorded frame " << i;
      }
      EXPECT_EQ(depthMm(rec->read(i)).data, sourceDepthMm(size_t(std::lround(t * 30.0)) % source_->size()).data)
          << "recorded frame " << i;
    }
    EXPECT_NE(io::readTextFile((scene / "scene.yaml").string()).find("log: log.klg"), std::string::npos);
    EXPECT_GT(io::readTumTrajectory((scene / "trajectory.txt").string()).size(), 0u);
    EXPECT_TRUE(fs::exists(scene / "map.ply"));
    if (!HasFailure()) std::printf("scan recorded %zu frames while fusing, depth bit-identical to the source\n", rec->size());
  }

  // The source frame's depth in mm, as the sensor sends it.
  ImageU16 sourceDepthMm(size_t index) {
    const Frame f = source_->read(index);
    ImageU16 mm(f.depth.width, f.depth.height);
    for (size_t i = 0; i < mm.data.size(); ++i)
      mm.data[i] = uint16_t(std::lround(f.depth.data[i] * 1000.0));
    return mm;
  }

  static ImageU16 depthMm(const Frame& f) {
    ImageU16 mm(f.depth.width, f.depth.height);
    for (size_t i = 0; i < mm.data.size(); ++i) mm.data[i] = uint16_t(std::lround(f.depth.data[i] * 1000.0));
    return mm;
  }

  fs::path log_;
  std::unique_ptr<io::FrameSource> source_;
};

TEST_F(VirtualSensor, IsListedWithItsModes) {
  const auto sensors = listSensors();
  ASSERT_EQ(sensors.size(), 1u);  // our driver folder holds only the virtual and file drivers
  EXPECT_EQ(sensors[0].uri, kUri);
  ASSERT_EQ(sensors[0].depth_modes.size(), 1u);
  EXPECT_EQ(sensors[0].depth_modes[0].width, 640);
  EXPECT_EQ(sensors[0].depth_modes[0].fps, 30);
  EXPECT_EQ(sensors[0].depth_modes[0].pixel_format, "depth 1 mm");
  ASSERT_EQ(sensors[0].color_modes.size(), 1u);
  EXPECT_EQ(sensors[0].color_modes[0].pixel_format, "RGB888");
  EXPECT_TRUE(sensors[0].registration);

  std::string out;
  ASSERT_EQ(vklabel("devices --sensors", &out), 0) << out;
  EXPECT_NE(out.find(kUri), std::string::npos) << out;
  EXPECT_NE(out.find("640x480@30 (depth 1 mm)"), std::string::npos) << out;
}

TEST_F(VirtualSensor, StreamsTheLogWithDeviceIntrinsicsAndTimestamps) {
  Openni2Stream stream({});  // the first device, 640x480 @ 30
  EXPECT_NE(stream.describe().find("registration on, frame sync on"), std::string::npos)
      << stream.describe();
  const Intrinsics& k = stream.camera().intrinsics;
  EXPECT_NEAR(k.fx, 585.0, 1e-3);  // 7-Scenes' camera, through the device's fields of view
  EXPECT_NEAR(k.fy, 585.0, 1e-3);
  int taken = 0;
  while (auto f = stream.next()) {
    ++taken;
    const size_t i = size_t(f->frame.index);
    ASSERT_LT(i, size_t(kFrames));
    EXPECT_NEAR(f->frame.timestamp, i / 30.0, 1e-6);
    EXPECT_EQ(f->raw_depth.data, sourceDepthMm(i).data) << "frame " << i;
    EXPECT_EQ(f->frame.color.data, source_->read(i).color.data) << "frame " << i;
    if (i + 1 == size_t(kFrames)) break;
  }
  EXPECT_GT(taken, 0);
  const StreamStats s = stream.stats();
  EXPECT_EQ(s.received, uint64_t(kFrames));
  EXPECT_EQ(s.lost, 0u);
  EXPECT_EQ(s.taken + s.skipped, s.received);
}

TEST_F(VirtualSensor, FramesTheDeviceLostAreCountedAndKeepTheirNumbers) {
  ::setenv("VKLABEL_VSENSOR_DROP_EVERY", "3", 1);  // the device loses frames 2 and 5 of 0..7
  Openni2Stream stream({});
  ::unsetenv("VKLABEL_VSENSOR_DROP_EVERY");
  while (auto f = stream.next()) {
    const size_t i = size_t(f->frame.index);
    EXPECT_NE(i % 3, 2u) << "a lost frame's number was reused";
    EXPECT_EQ(f->raw_depth.data, sourceDepthMm(i).data) << "frame " << i;
    if (i + 1 == size_t(kFrames)) break;
  }
  const StreamStats s = stream.stats();
  EXPECT_EQ(s.received, 6u);
  EXPECT_EQ(s.lost, 2u);
}

TEST_F(VirtualSensor, RecordsKlgWithBitIdenticalDepth) {
  recordKlgAndCompare("openni2_record_klg", kFrames);
}

// tools/record_check.sh runs it: too slow for CI (1000 frames at 30 Hz).
TEST_F(VirtualSensor, DISABLED_Records1000FramesEqualToTheSource) {
  const char* frames = std::getenv("VKLABEL_RECORD_CHECK_FRAMES");
  recordKlgAndCompare("openni2_record_1000", frames ? std::atoi(frames) : 1000);
}

TEST_F(VirtualSensor, OniPlaysBackThroughTheFileDriverWithIdenticalFrames) {
  const fs::path dir = test::freshOutputDir("openni2_record_oni");
  const fs::path oni = dir / "rec.oni", played = dir / "played";
  std::string text;
  ASSERT_EQ(vklabel("record " + std::string(kUri) + " " + oni.string() + " --frames " +
                        std::to_string(kFrames), &text), 0) << text;
  ASSERT_TRUE(fs::exists(oni)) << text;
  // The .oni's URI is its path; playing it to a folder stores everything losslessly.
  ASSERT_EQ(vklabel("record " + oni.string() + " " + played.string(), &text), 0) << text;
  EXPECT_NE(text.find("OpenNI2 recording"), std::string::npos) << text;
  auto rec = io::openLog(played.string());
  // OpenNI's recorder starts and stops on its own thread: it may miss the first or the last
  // source frame (not both), and its timestamps then start at the first frame it got. The
  // frames it has are consecutive source frames, identical.
  ASSERT_GE(rec->size(), size_t(kFrames) - 1) << text;
  const ImageU16 first = depthMm(rec->read(0));
  const size_t k0 = first.data == sourceDepthMm(0).data ? 0 : 1;
  ASSERT_LE(k0 + rec->size(), size_t(kFrames)) << text;
  for (size_t i = 0; i < rec->size(); ++i) {
    const Frame f = rec->read(i);
    EXPECT_EQ(depthMm(f).data, sourceDepthMm(k0 + i).data) << "frame " << i << " (source frame " << k0 + i << ")";
    EXPECT_EQ(f.color.data, source_->read(k0 + i).color.data) << "frame " << i << " (source frame " << k0 + i << ")";
    if (i > 0) {
      EXPECT_NEAR(f.timestamp - rec->read(i - 1).timestamp, 1.0 / 30.0, 2e-3) << "frame " << i;
    }
  }
}

TEST_F(VirtualSensor, CtrlCStopsAndClosesTheFile) {
  const fs::path out = test::freshOutputDir("openni2_ctrl_c") / "rec.klg";
  std::string text;
  // The sensor would stream for 10 s; Ctrl-C after one.
  const int rc = vklabel("record first " + out.string() + " 2>&1 & pid=$!; sleep 1; kill -INT $pid; wait $pid",
                         &text, "", 300);
  EXPECT_EQ(rc, 0) << text;
  auto rec = io::openLog(out.string());
  EXPECT_GT(rec->size(), 0u);
  EXPECT_LT(rec->size(), 300u);
  EXPECT_NE(text.find(std::to_string(rec->size()) + " frames written"), std::string::npos) << text;
  for (size_t i = 0; i < rec->size(); ++i) EXPECT_EQ(depthMm(rec->read(i)).data, sourceDepthMm(i).data);
}

TEST_F(VirtualSensor, DisconnectClosesTheRecordingWithOneMessage) {
  const fs::path out = test::freshOutputDir("openni2_disconnect") / "rec.klg";
  std::string text;
  const int rc = vklabel("record first " + out.string(), &text, "VKLABEL_VSENSOR_DISCONNECT_AFTER=5");
  EXPECT_EQ(rc, 1) << text;
  const size_t at = text.find("disconnected");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.find("disconnected", at + 1), std::string::npos) << "one message:\n" << text;
  EXPECT_NE(text.find("closed and readable"), std::string::npos) << text;
  auto rec = io::openLog(out.string());
  EXPECT_EQ(rec->size(), 5u);
  for (size_t i = 0; i < rec->size(); ++i) EXPECT_EQ(depthMm(rec->read(i)).data, sourceDepthMm(i).data);
}

TEST_F(VirtualSensor, ScanRecordsTheSensorIntoACompleteScene) {
  scanAndCompare("openni2_scan", 12, 1);
}

// tools/record_check.sh runs it: a 1000-frame replay recorded while fusing (35 s at 30 Hz).
TEST_F(VirtualSensor, DISABLED_ScanRecords1000FramesEqualToTheSource) {
  scanAndCompare("openni2_scan_1000", 35, 1000);
}

}  // namespace
}  // namespace vklabel::capture
