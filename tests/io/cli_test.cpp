// `vklabel info` and `vklabel convert` on every RGB-D log of the data folder, and on bad input.
#include <gtest/gtest.h>

#include "tests/io/io_test_util.h"

namespace vklabel::test {
namespace {

std::string quoted(const fs::path& p) {
  std::string s = "'";  // (not "'" + ...: GCC 12 warns falsely on that, -Wrestrict)
  s += p.string();
  s += "'";
  return s;
}

std::string info(const fs::path& log, int* rc, const std::string& extra = "") {
  std::string out;
  *rc = runCommand(vklabelBinary() + " info " + quoted(log) + extra, &out);
  return out;
}

void expectContains(const std::string& out, std::initializer_list<std::string> parts) {
  for (const auto& p : parts)
    EXPECT_NE(out.find(p), std::string::npos) << "'" << p << "' not in:\n" << out;
}

// Exit status 1 and exactly one line: "vklabel: error: ...".
void expectOneLineError(const std::string& command, std::initializer_list<std::string> parts) {
  std::string out;
  EXPECT_EQ(runCommand(command, &out), 1) << out;
  EXPECT_EQ(out.rfind("vklabel: error: ", 0), 0u) << out;
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.find('\n'), out.size() - 1) << "not one line:\n" << out;
  expectContains(out, parts);
}

TEST(CliInfo, SevenScenes) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  int rc;
  const std::string out = info(d, &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       7-Scenes", "frames:       500", "resolution:   640x480",
                       "depth scale:  1000 units per metre", "duration:     16.633 s",
                       "fx=585 fy=585 cx=320 cy=240 (camera-intrinsics.txt)",
                       "ground truth: 500 poses", "valid depth 89.2%", "..3.493 m"});
}

TEST(CliInfo, Open3d) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  int rc;
  const std::string out = info(d, &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       Open3D/Redwood", "frames:       5",
                       "(camera_primesense.json)", "ground truth: 5 poses", "colour 640x480"});
}

TEST(CliInfo, TumAndYcbvFoldersBuiltFromRealFrames) {
  const fs::path dir = freshOutputDir("io_cli_folders");
  const fs::path tum = makeTumLog(dir / "tum");
  const fs::path ycbv = makeYcbvFolder(dir / "ycbv");
  if (tum.empty()) GTEST_SKIP() << missingDataReason("tum-single-frame");
  if (ycbv.empty()) GTEST_SKIP() << missingDataReason("ycbv-frames");
  int rc;
  std::string out = info(tum, &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       TUM RGB-D", "frames:       3", "depth scale:  5000 units",
                       "format default (TUM ROS defaults)", "ground truth: 2 poses"});
  out = info(ycbv, &rc, " --fx 1000 --depth-scale 10000");
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       plain folder", "frames:       1", "fx=1000 fy=1067.487",
                       "camera.yaml; command line: fx, depth scale", "ground truth: none"});
}

TEST(CliInfo, WarnsWhenNoCameraFileIsFound) {
  VKLABEL_REQUIRE_DATA(d, "open3d-rgbd");
  const fs::path dir = freshOutputDir("io_cli_no_camera");
  linkTo(d / "color", dir / "log" / "color");
  linkTo(d / "depth", dir / "log" / "depth");
  int rc;
  const std::string out = info(dir / "log", &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"vklabel info: warning: ", "no camera file (looked for camera.yaml, camera.json,",
                       "fx=525 fy=525 cx=319.5 cy=239.5 (format default (Open3D PrimeSense))"});
}

TEST(CliConvert, SevenScenesToKlgAndFolder) {
  VKLABEL_REQUIRE_DATA(d, "7scenes-redkitchen-seq01");
  const fs::path dir = freshOutputDir("io_cli_convert");
  std::string out;
  ASSERT_EQ(runCommand(vklabelBinary() + " convert " + quoted(d) + " " + quoted(dir / "k.klg") +
                           " --start 100 --frames 6",
                       &out),
            0)
      << out;
  expectContains(out, {"convert: 6/6 frames", "wrote 6 frames"});
  int rc;
  out = info(dir / "k.klg", &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       ElasticFusion klg", "frames:       6",
                       "duration:     0.167 s", "fx=585 fy=585 cx=320 cy=240 (k.yaml)"});

  ASSERT_EQ(runCommand(vklabelBinary() + " convert " + quoted(dir / "k.klg") + " " +
                           quoted(dir / "folder"),
                       &out),
            0)
      << out;
  out = info(dir / "folder", &rc);
  EXPECT_EQ(rc, 0) << out;
  expectContains(out, {"format:       plain folder", "frames:       6", "(camera.yaml)"});
}

TEST(CliErrors, OneLineMessages) {
  const std::string bin = vklabelBinary();
  expectOneLineError(bin + " info /nonexistent/log", {"/nonexistent/log", "no such file"});

  const fs::path dir = freshOutputDir("io_cli_errors");
  writeText(dir / "tum/rgb.txt", "1.0 rgb/a.png\n1.1 rgb/b.png extra\n");
  writeText(dir / "tum/depth.txt", "1.0 depth/a.png\n");
  expectOneLineError(bin + " info " + quoted(dir / "tum"), {"rgb.txt:2:"});

  std::vector<uint8_t> klg = {3, 0, 0, 0, 1, 2, 3};  // 3 frames promised, 3 bytes given
  writeBytes(dir / "t.klg", klg);
  expectOneLineError(bin + " info " + quoted(dir / "t.klg"),
                     {"t.klg: frame 0: truncated (expected 20 bytes, file ends at 7)"});

  expectOneLineError(bin + " convert " + quoted(dir / "t.klg") + " " + quoted(dir / "o.klg"),
                     {"t.klg: frame 0: truncated"});
  EXPECT_FALSE(fs::exists(dir / "o.klg"));
}

// CLI11's number checks pass NaN and infinity; every floating-point option refuses them, and a
// negative frame count is not "all frames" (issue #27).
TEST(CliErrors, NonFiniteNumbersAndNegativeCountsAreRefused) {
  const std::string bin = vklabelBinary();
  for (const std::string& args : {std::string(" render /nonexistent --delta nan"),
                                  std::string(" eval rpe a b --max-diff nan"),
                                  std::string(" fuse /nonexistent -o /nonexistent --rgb-weight -nan")}) {
    std::string out;
    EXPECT_NE(runCommand(bin + args, &out), 0) << args;
    EXPECT_NE(out.find("is not a finite number"), std::string::npos) << args << ":\n" << out;
  }
  std::string out;
  EXPECT_NE(runCommand(bin + " fuse /nonexistent -o /nonexistent --frames -5", &out), 0);
  EXPECT_NE(out.find("--frames: Value -5 not in range 1"), std::string::npos) << out;
}

TEST(CliHelp, ShowsDefaults) {
  const std::string bin = vklabelBinary();
  std::string out;
  ASSERT_EQ(runCommand(bin + " fuse --help", &out), 0) << out;
  expectContains(out, {"--start INT:NONNEGATIVE=0", "--capacity UINT:UINT in [1 - 67108863]=4000000",
                       "--depth-cutoff FLOAT:POSITIVE=3", "--downsample INT:INT in [1 - 8]=1"});
  // A sentinel (-1 = all frames, an empty list) shows as the words the help gives, not as a value.
  EXPECT_EQ(out.find("=-1"), std::string::npos) << out;
  EXPECT_EQ(out.find("=[]"), std::string::npos) << out;
  ASSERT_EQ(runCommand(bin + " render --help", &out), 0) << out;
  expectContains(out, {"--delta FLOAT:NONNEGATIVE=0.015", "--batch UINT:INT in [1 - 256]=8"});
  ASSERT_EQ(runCommand(bin + " align S 3point --help", &out), 0) << out;
  expectContains(out, {"--crop FLOAT:POSITIVE=0.01", "--voxel FLOAT:POSITIVE=0.003"});
  ASSERT_EQ(runCommand(bin + " bench fuse --help", &out), 0) << out;
  expectContains(out, {"--interleave INT:NONNEGATIVE=25", "--frame-reader TEXT:{auto,thread,inline}=auto"});
}

TEST(CliErrors, UnknownCommandsAreNamed) {
  const std::string bin = vklabelBinary();
  expectOneLineError(bin + " fuze", {"unknown command 'fuze'; did you mean 'fuse'?"});
  expectOneLineError(bin + " align S tabel", {"unknown align command 'tabel'; did you mean 'table'?"});
  expectOneLineError(bin + " bench rendr", {"unknown bench command 'rendr'; did you mean 'render'?"});
  expectOneLineError(bin + " xyzzy", {"unknown command 'xyzzy'; commands: devices, info,", "(vklabel --help)"});
  expectOneLineError(bin + " align S", {"vklabel align needs a command: pick, table, 3point", "(vklabel align --help)"});
}

}  // namespace
}  // namespace vklabel::test
