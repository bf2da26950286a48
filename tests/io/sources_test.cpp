// The folder readers on the real data, TUM association, and bad input.
#include <gtest/gtest.h>

#include "core/io/detail/sources.h"
#include "core/io/folder_writer.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

using namespace vklabel::io;

double validFraction(const ImageF32& depth) {
  size_t n = 0;
  for (float d : depth.data) n += d > 0;
  return double(n) / double(depth.pixels());
}

TEST(SevenScenes, ReadsRealSequence) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  EXPECT_EQ(detectLogFormat(d.string()), LogFormat::SevenScenes);
  auto src = openLog(d.string());
  ASSERT_EQ(src->size(), 500u);
  EXPECT_DOUBLE_EQ(src->timestamp(30), 1.0);  // 30 Hz, frame i at i / 30 s
  EXPECT_EQ(src->camera().intrinsics.fx, 585.0);
  EXPECT_EQ(src->camera().intrinsics.cx, 320.0);
  EXPECT_EQ(src->camera().depth_units_per_metre, 1000.0);
  EXPECT_EQ(src->cameraOrigin(), "camera-intrinsics.txt");
  const auto gt = src->groundTruth();
  ASSERT_TRUE(gt);
  ASSERT_EQ(gt->size(), 500u);
  // frame-000000.pose.txt, last column.
  EXPECT_NEAR(gt->poses[0].T_world_camera.translation().x(), -0.34045634, 1e-9);
  EXPECT_NEAR(gt->poses[0].T_world_camera.translation().z(), 0.29656917, 1e-9);

  const Frame f = src->read(0);
  EXPECT_EQ(f.index, 0);
  ASSERT_EQ(f.depth.width, 640);
  ASSERT_EQ(f.color.width, 640);
  EXPECT_EQ(f.color_stored.codec, StoredImage::Codec::Jpeg);
  EXPECT_EQ(f.color_stored.bytes, readBytes(d / "frame-000000.color.jpg"));
  const ImageU16 raw = readPngU16((d / "frame-000000.depth.png").string());
  for (size_t i = 0; i < raw.data.size(); i += 997)
    EXPECT_EQ(f.depth.data[i], float(raw.data[i] / 1000.0));  // millimetres
  EXPECT_NEAR(validFraction(f.depth), 1.0 - 0.10826, 1e-4);
}

// The same frames without a camera file: the format's defaults, and one warning that says so.
TEST(Open3d, WarnsWhenDefaultsStandInForTheCamera) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  const fs::path dir = freshOutputDir("io_open3d_no_camera");
  linkTo(d / "color", dir / "color");
  linkTo(d / "depth", dir / "depth");
  auto src = openLog(dir.string());
  EXPECT_EQ(src->cameraOrigin(), "format default (Open3D PrimeSense)");
  const std::string w = src->cameraWarning();
  for (const char* part : {"no camera file (looked for camera.yaml, camera.json, camera_primesense.json, "
                           "camera_intrinsic.json): using the format default (Open3D PrimeSense): 640x480 fx=525 "
                           "fy=525 cx=319.5 cy=239.5, 1000 depth units per metre", "/camera.yaml", "--camera FILE"})
    EXPECT_NE(w.find(part), std::string::npos) << w;
  // The four intrinsics on the command line are a calibration: no warning.
  LogOptions given;
  given.fx = given.fy = 500.0;
  given.cx = given.cy = 200.0;
  EXPECT_EQ(openLog(dir.string(), given)->cameraWarning(), "");
}

TEST(Open3d, ReadsRealFolder) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  EXPECT_EQ(detectLogFormat(d.string()), LogFormat::Redwood);
  auto src = openLog(d.string());
  ASSERT_EQ(src->size(), 5u);
  EXPECT_EQ(src->cameraOrigin(), "camera_primesense.json");
  EXPECT_EQ(src->cameraWarning(), "");
  EXPECT_EQ(src->camera().intrinsics.cy, 239.5);
  ASSERT_TRUE(src->groundTruth());
  EXPECT_EQ(src->groundTruth()->size(), 5u);
  const Frame f = src->read(4);
  EXPECT_DOUBLE_EQ(f.timestamp, 4.0 / 30.0);
  const ImageU16 raw = readPngU16((d / "depth/00004.png").string());
  EXPECT_EQ(f.depth.at(320, 240), float(raw.at(320, 240) / 1000.0));
  EXPECT_EQ(f.color.height, 480);
}

TEST(Tum, ReadsFolderBuiltFromRealFrame) {
  const fs::path dir = makeTumLog(freshOutputDir("io_tum") / "log");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  EXPECT_EQ(detectLogFormat(dir.string()), LogFormat::Tum);
  auto src = openLog(dir.string());
  ASSERT_EQ(src->size(), 3u);
  // Frames take the depth timestamp.
  EXPECT_DOUBLE_EQ(src->timestamp(0), 1305031102.160407);
  EXPECT_DOUBLE_EQ(src->timestamp(2), 1305031102.262886);
  EXPECT_EQ(src->camera().intrinsics.fx, 525.0);
  EXPECT_EQ(src->camera().intrinsics.cx, 319.5);
  EXPECT_EQ(src->camera().depth_units_per_metre, 5000.0);
  ASSERT_TRUE(src->groundTruth());
  EXPECT_EQ(src->groundTruth()->size(), 2u);
  const Frame f = src->read(1);
  const ImageU16 raw = readPngU16(dataPath("tum-single-frame/TUM_depth.png").string());
  for (size_t i = 0; i < raw.data.size(); i += 1009)
    EXPECT_EQ(f.depth.data[i], float(raw.data[i] / 5000.0));
  // 8-bit RGB PNG colour: its file's bytes, for exporters to copy.
  EXPECT_EQ(f.color_stored.codec, StoredImage::Codec::Png);
  EXPECT_EQ(f.color_stored.bytes, readBytes(dataPath("tum-single-frame/TUM_color.png")));
  EXPECT_EQ(f.color.width, 640);
}

TEST(Tum, CameraFileAndOverrides) {
  const fs::path dir = makeTumLog(freshOutputDir("io_tum_camera") / "log");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  writeText(dir / "camera.yaml",
            "width: 640\nheight: 480\nfx: 517.3\nfy: 516.5\ncx: 318.6\ncy: 255.3\n");
  LogOptions opts;
  opts.cy = 250.0;
  auto src = openLog(dir.string(), opts);
  EXPECT_EQ(src->camera().intrinsics.fx, 517.3);
  EXPECT_EQ(src->camera().intrinsics.cy, 250.0);
  EXPECT_EQ(src->camera().depth_units_per_metre, 5000.0);  // not in the file: format default
  EXPECT_EQ(src->cameraOrigin(), "camera.yaml; command line: cy");
}

TEST(Tum, AssociationMatchesAssociatePy) {
  // Expected pairs computed with TUM's associate.py logic on the same numbers.
  const std::vector<double> rgb = {1.000, 1.033, 1.066, 1.100, 2.000, 5.000, 5.012, 7.000, 9.0};
  const std::vector<double> depth = {0.990, 1.030, 1.031, 1.070, 1.150, 3.000,
                                     5.010, 6.990, 7.010, 9.02,  8.98};
  const auto m = detail::associateTimestamps(rgb, depth);
  const std::vector<std::pair<size_t, size_t>> expected = {{0, 0}, {1, 2}, {2, 3},
                                                           {6, 6}, {7, 7}, {8, 10}};
  EXPECT_EQ(m, expected);
}

TEST(Tum, AssociationThroughTheReader) {
  const fs::path dir = freshOutputDir("io_tum_assoc");
  writeText(dir / "rgb.txt",
            "# rgb\n1.000 rgb/a.png\n1.033 rgb/b.png\n\n5.000 rgb/c.png\n5.012 rgb/d.png\n");
  writeText(dir / "depth.txt", "1.031 depth/a.png\n0.990 depth/b.png\n5.010 depth/c.png\n");
  auto src = openLog(dir.string());
  ASSERT_EQ(src->size(), 3u);  // 5.000 loses 5.010 to the closer 5.012
  EXPECT_DOUBLE_EQ(src->timestamp(0), 0.990);
  EXPECT_DOUBLE_EQ(src->timestamp(1), 1.031);
  EXPECT_DOUBLE_EQ(src->timestamp(2), 5.010);
  // Frame 0 pairs depth 0.990 with rgb 1.000; its depth file does not exist.
  expectError([&] { src->read(0); }, {(dir / "depth/b.png").string(), "no such file"});
}

TEST(PlainFolder, ReadsYcbvFrame) {
  const fs::path dir = makeYcbvFolder(freshOutputDir("io_ycbv") / "log");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycbv-frames");
  EXPECT_EQ(detectLogFormat(dir.string()), LogFormat::Folder);
  auto src = openLog(dir.string());
  ASSERT_EQ(src->size(), 1u);
  EXPECT_EQ(src->camera().intrinsics.fx, 1066.778);
  EXPECT_EQ(src->camera().depth_units_per_metre, 10000.0);
  EXPECT_FALSE(src->groundTruth());
  const Frame f = src->read(0);
  const ImageU16 raw = readPngU16(dataPath("ycbv-frames/000001-depth.png").string());
  EXPECT_EQ(f.depth.at(300, 200), float(raw.at(300, 200) / 10000.0));
  EXPECT_NEAR(validFraction(f.depth), 1.0 - 0.09966, 1e-4);
}

TEST(PlainFolder, TimestampsFile) {
  const fs::path dir = makeYcbvFolder(freshOutputDir("io_ycbv_ts") / "log");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycbv-frames");
  writeText(dir / "timestamps.txt", "# seconds\n12.5\n");
  EXPECT_DOUBLE_EQ(openLog(dir.string())->timestamp(0), 12.5);
  writeText(dir / "timestamps.txt", "# seconds\n12.5 13\n");
  expectError([&] { openLog(dir.string()); }, {"timestamps.txt:2:", "expected one timestamp"});
}

TEST(PlainFolder, WriterRoundTripIsExact) {
  const fs::path dir = freshOutputDir("io_folder_writer");
  const fs::path tum = makeTumLog(dir / "tum");
  if (tum.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  auto src = openLog(tum.string());
  {
    FolderWriter w((dir / "out").string(), src->camera());
    w.setGroundTruth(*src->groundTruth());
    for (size_t i = 0; i < src->size(); ++i) w.write(src->read(i));
    EXPECT_FALSE(fs::exists(dir / "out"));  // only the temporary folder until close()
    w.close();
  }
  auto back = openLog((dir / "out").string());
  EXPECT_EQ(back->format(), LogFormat::Folder);
  ASSERT_EQ(back->size(), 3u);
  EXPECT_EQ(back->camera().depth_units_per_metre, 5000.0);  // the source's units: exact
  EXPECT_EQ(back->groundTruth()->size(), 2u);
  for (size_t i = 0; i < 3; ++i) {
    const Frame a = src->read(i), b = back->read(i);
    EXPECT_EQ(a.timestamp, b.timestamp);
    EXPECT_EQ(a.depth.data, b.depth.data);
    EXPECT_EQ(a.color.data, b.color.data);  // PNG: lossless
  }
  // A writer that is not closed leaves nothing behind.
  { FolderWriter w((dir / "partial").string(), src->camera()); w.write(src->read(0)); }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
}

// --- Bad input ---------------------------------------------------------------------------------

// Half of one format's markers is refused with what is missing, not read as another format with
// that format's defaults (issue #27: a TUM folder without rgb.txt was Redwood at 1000 units/m).
TEST(SourceErrors, PartialFoldersAreRefusedNotGuessed) {
  const fs::path tum = makeTumLog(freshOutputDir("io_partial_tum") / "log");
  if (tum.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  fs::remove(tum / "rgb.txt");
  expectError([&] { detectLogFormat(tum.string()); },
              {tum.string(), "a TUM folder needs rgb.txt and depth.txt", "has depth.txt but no rgb.txt"});
  const fs::path plain = makeYcbvFolder(freshOutputDir("io_partial_plain") / "log");
  writeText(plain / "timestamps.txt", "0\n");
  fs::remove(plain / "camera.yaml");
  expectError([&] { openLog(plain.string()); }, {plain.string(), "needs its camera.yaml", "--camera FILE"});
  // Given the camera, the same folder is a plain folder.
  const fs::path camera = freshOutputDir("io_partial_camera") / "camera.yaml";
  writeText(camera, "width: 640\nheight: 480\nfx: 1066.778\nfy: 1067.487\ncx: 312.9869\ncy: 241.3109\n"
                    "depth_units_per_metre: 10000\n");
  LogOptions options;
  options.camera_file = camera.string();
  EXPECT_EQ(detectLogFormat(plain.string(), options), LogFormat::Folder);
  EXPECT_EQ(openLog(plain.string(), options)->camera().depth_units_per_metre, 10000.0);
}

TEST(SourceErrors, MissingLog) {
  expectError([] { openLog("/nonexistent/log"); }, {"/nonexistent/log", "no such file"});
}

TEST(SourceErrors, MalformedTimestampLine) {
  const fs::path dir = freshOutputDir("io_tum_bad_line");
  writeText(dir / "rgb.txt", "# rgb\n1.0 rgb/a.png\n1.1rgb/b.png\n");
  writeText(dir / "depth.txt", "1.0 depth/a.png\n");
  expectError([&] { openLog(dir.string()); },
              {(dir / "rgb.txt").string() + ":3:", "expected 'timestamp filename'",
               "1.1rgb/b.png"});
  writeText(dir / "rgb.txt", "1.0 rgb/a.png\n");
  writeText(dir / "depth.txt", "1.0 depth/a.png\nnan depth/b.png\n");
  expectError([&] { openLog(dir.string()); }, {(dir / "depth.txt").string() + ":2:"});
}

TEST(SourceErrors, DepthOfWrongSize) {
  const fs::path dir = makeYcbvFolder(freshOutputDir("io_wrong_size") / "log",
                                      "width: 320\nheight: 240\nfx: 500\nfy: 500\ncx: 160\n"
                                      "cy: 120\ndepth_units_per_metre: 10000\n");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycbv-frames");
  auto src = openLog(dir.string());
  expectError([&] { src->read(0); },
              {(dir / "depth/000001.png").string(), "640x480", "camera is 320x240"});
}

TEST(SourceErrors, CorruptDepthPngInLog) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  const fs::path dir = freshOutputDir("io_corrupt_in_log");
  linkTo(d / "color/00000.jpg", dir / "color/00000.jpg");
  auto bytes = readBytes(d / "depth/00000.png");
  bytes.resize(bytes.size() - 5000);
  writeBytes(dir / "depth/00000.png", bytes);
  auto src = openLog(dir.string());
  expectError([&] { src->read(0); }, {(dir / "depth/00000.png").string(), "truncated"});
}

TEST(SourceErrors, PlainFolderNeedsDepthScale) {
  const fs::path dir = makeYcbvFolder(freshOutputDir("io_no_scale") / "log",
                                      "width: 640\nheight: 480\nfx: 1066\nfy: 1067\n"
                                      "cx: 313\ncy: 241\n");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycbv-frames");
  expectError([&] { openLog(dir.string()); },
              {(dir / "camera.yaml").string(), "missing key 'depth_units_per_metre'"});
}

TEST(SourceErrors, SevenScenesGapAndCountMismatch) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_7s_gap");
  for (const char* n : {"000000", "000002"})
    for (const char* ext : {".color.jpg", ".depth.png"})
      linkTo(d / (std::string("frame-") + n + ext), dir / (std::string("frame-") + n + ext));
  expectError([&] { openLog(dir.string()); }, {dir.string(), "frame 1 is missing"});

  const fs::path red = freshOutputDir("io_redwood_count");
  linkTo(dataPath("open3d-rgbd/color/00000.jpg"), red / "color/00000.jpg");
  linkTo(dataPath("open3d-rgbd/color/00001.jpg"), red / "color/00001.jpg");
  linkTo(dataPath("open3d-rgbd/depth/00000.png"), red / "depth/00000.png");
  expectError([&] { openLog(red.string()); }, {red.string(), "2 colour images", "1 depth images"});
}

TEST(SourceErrors, FrameOutOfRange) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  auto src = openLog(d.string());
  expectError([&] { src->read(5); }, {d.string(), "frame 5 out of range"});
}

}  // namespace
}  // namespace vklabel::test
