// The recorder: what it writes reads back equal (depth bit-identical in .klg, everything in a
// folder), a full queue drops and counts with one warning instead of blocking, and a .oni needs an
// OpenNI2 source.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/capture/recorder.h"
#include "core/io/frame_source.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel::capture {
namespace {

CameraModel smallCamera() {
  CameraModel c;
  c.intrinsics = test::centredCamera(64, 48, 60.0);
  c.depth_units_per_metre = 1000.0;
  return c;
}

// Depth in whole millimetres as a sensor gives it, with invalid pixels, and a colour pattern.
StreamFrame syntheticFrame(const CameraModel& cam, int index) {
  StreamFrame f;
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  f.raw_depth = ImageU16(w, h);
  f.frame.index = index;
  f.frame.timestamp = index / 30.0;
  f.frame.intrinsics = cam.intrinsics;
  f.frame.depth = ImageF32(w, h);
  f.frame.color = ImageRgb8(w, h);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const uint16_t mm = (u + v) % 7 == 0 ? 0 : uint16_t(400 + 37 * u + 11 * v + index);
      f.raw_depth.at(u, v) = mm;
      f.frame.depth.at(u, v) = float(mm / 1000.0);
      for (int c = 0; c < 3; ++c) f.frame.color.at(u, v, c) = uint8_t(u * 4 + c * 60 + index);
    }
  f.arrival = Clock::now();
  return f;
}

ImageU16 depthMm(const Frame& f) {
  ImageU16 mm(f.depth.width, f.depth.height);
  for (size_t i = 0; i < mm.data.size(); ++i) mm.data[i] = uint16_t(std::lround(f.depth.data[i] * 1000.0));
  return mm;
}

TEST(Recorder, KlgHoldsEveryFrameWithBitIdenticalDepth) {
  const CameraModel cam = smallCamera();
  const std::string path = (test::freshOutputDir("recorder_klg") / "rec.klg").string();
  auto rec = openRecorder(path, cam);
  std::vector<StreamFrame> frames;
  for (int i = 0; i < 12; ++i) frames.push_back(syntheticFrame(cam, i));
  for (const auto& f : frames) rec->push(f);
  const RecorderStats s = rec->close();
  EXPECT_EQ(s.written, 12u);
  EXPECT_EQ(s.dropped, 0u);
  auto log = io::openLog(path);
  ASSERT_EQ(log->size(), 12u);
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame f = log->read(i);
    EXPECT_EQ(depthMm(f).data, frames[i].raw_depth.data) << "frame " << i;
    EXPECT_NEAR(f.timestamp, frames[i].frame.timestamp, 1e-6);
    EXPECT_EQ(f.color.width, 64);  // JPEG: lossy by the .klg rules
  }
}

TEST(Recorder, FolderIsLossless) {
  const CameraModel cam = smallCamera();
  const std::string path = (test::freshOutputDir("recorder_folder") / "rec").string();
  auto rec = openRecorder(path, cam);
  const StreamFrame frame = syntheticFrame(cam, 3);
  rec->push(frame);
  EXPECT_EQ(rec->close().written, 1u);
  auto log = io::openLog(path);
  ASSERT_EQ(log->size(), 1u);
  const Frame f = log->read(0);
  EXPECT_EQ(depthMm(f).data, frame.raw_depth.data);
  EXPECT_EQ(f.color.data, frame.frame.color.data);
}

TEST(Recorder, FullQueueDropsAndCountsWithOneWarning) {
  const CameraModel cam = smallCamera();
  const std::string path = (test::freshOutputDir("recorder_drops") / "rec.klg").string();
  std::vector<std::string> warnings;
  RecorderOptions options;
  options.queue_frames = 1;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  auto rec = openRecorder(path, cam, options);
  const StreamFrame frame = syntheticFrame(cam, 0);
  // Far faster than one writer thread encodes: the one-frame queue must overflow.
  for (int i = 0; i < 200; ++i) rec->push(frame);
  const RecorderStats s = rec->close();
  EXPECT_GT(s.dropped, 0u);
  EXPECT_EQ(s.written + s.dropped, 200u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("cannot keep up"), std::string::npos) << warnings[0];
  EXPECT_EQ(io::openLog(path)->size(), s.written);  // the gap is counted, the file is whole
}

TEST(Recorder, OniNeedsAnOpenni2Source) {
  const std::string path = (test::freshOutputDir("recorder_oni") / "rec.oni").string();
  try {
    openRecorder(path, smallCamera());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("needs an OpenNI2 device"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vklabel::capture
