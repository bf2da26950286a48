// `vklabel eval ate|rpe` end to end: printed numbers, --plot PNG, --json, and one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/io/image_io.h"
#include "tests/support/test_support.h"

namespace fs = std::filesystem;
using namespace vklabel;

namespace {

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(EvalCli, AteWithPlotAndJson) {
  const fs::path gt = test::dataPath("tum-trajectories/freiburg1_xyz-groundtruth.txt");
  const fs::path est = test::dataPath("tum-trajectories/freiburg1_xyz-rgbdslam.txt");
  if (gt.empty() || est.empty()) GTEST_SKIP() << "test data missing";
  const fs::path dir = test::freshOutputDir("eval_cli_ate");
  const fs::path png = dir / "out.png", json = dir / "out.json";
  std::string out;
  const int rc = test::runCommand(test::vklabelBinary() + " eval ate '" + gt.string() + "' '" + est.string() +
                                      "' --max-diff 0.02 --plot '" + png.string() + "' --json '" + json.string() + "'",
                                  &out);
  ASSERT_EQ(rc, 0) << out;
  // evo_ape tum GT EST -a --t_max_diff 0.02 (evo 1.38.1): 786 pairs, rmse 0.013473 m.
  EXPECT_TRUE(contains(out, "pairs used    786")) << out;
  EXPECT_TRUE(contains(out, "rmse           0.013473       13.473")) << out;
  EXPECT_TRUE(contains(out, "max            0.034727       34.727")) << out;

  EXPECT_TRUE(contains(readText(json), "\"rmse\": 0.01347346776990")) << readText(json);

  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 10000u);
  const ImageRgb8 img = io::readPngRgb8(png.string());
  EXPECT_EQ(img.width, 1000);
  EXPECT_EQ(img.height, 900);
  // Both trajectory colours and the error curve colour are drawn, on a mostly white page.
  size_t gt_px = 0, est_px = 0, err_px = 0, white = 0;
  for (size_t i = 0; i < img.pixels(); ++i) {
    const uint8_t* p = &img.data[i * 3];
    gt_px += p[0] == 31 && p[1] == 119 && p[2] == 180;
    est_px += p[0] == 255 && p[1] == 127 && p[2] == 14;
    err_px += p[0] == 214 && p[1] == 39 && p[2] == 40;
    white += p[0] == 255 && p[1] == 255 && p[2] == 255;
  }
  EXPECT_GT(gt_px, 2000u);
  EXPECT_GT(est_px, 2000u);
  EXPECT_GT(err_px, 2000u);
  EXPECT_GT(white, img.pixels() / 2);
}

TEST(EvalCli, RpeAndFormats) {
  const fs::path gt = test::dataPath("tum-trajectories/freiburg1_xyz-groundtruth.txt");
  const fs::path est = test::dataPath("tum-trajectories/freiburg1_xyz-rgbdslam.txt");
  const fs::path seven = test::dataPath("7scenes-redkitchen-seq01");
  if (gt.empty() || est.empty() || seven.empty()) GTEST_SKIP() << "test data missing";
  std::string out;
  int rc = test::runCommand(test::vklabelBinary() + " eval rpe '" + gt.string() + "' '" + est.string() +
                                "' --delta 1 --delta-unit f",
                            &out);
  ASSERT_EQ(rc, 0) << out;
  // evo_rpe tum GT EST --delta 1 --delta_unit f --t_max_diff 0.02: 785 pairs, rmse 0.005759 m,
  // with -r angle_deg 0.352827 deg.
  EXPECT_TRUE(contains(out, "intervals     785")) << out;
  EXPECT_TRUE(contains(out, "rmse           0.005759        5.759")) << out;
  EXPECT_TRUE(contains(out, "rmse           0.352827")) << out;

  // A 7-Scenes folder against itself: zero error.
  rc = test::runCommand(test::vklabelBinary() + " eval ate '" + seven.string() + "' '" + seven.string() + "'", &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(contains(out, "500 poses, 7-Scenes poses")) << out;
  EXPECT_TRUE(contains(out, "rmse           0.000000        0.000")) << out;
}

TEST(EvalCli, BadInputIsOneLineError) {
  const fs::path dir = test::freshOutputDir("eval_cli_bad");
  std::ofstream(dir / "bad.txt") << "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 0\n";
  std::string out;
  int rc = test::runCommand(test::vklabelBinary() + " eval ate '" + (dir / "bad.txt").string() + "' '" +
                                (dir / "missing.txt").string() + "'",
                            &out);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_TRUE(contains(out, "vklabel: error: ")) << out;
  EXPECT_TRUE(contains(out, "bad.txt:2: 7 values, expected 8")) << out;
  rc = test::runCommand(test::vklabelBinary() + " eval rpe a b --delta-unit x", &out);
  EXPECT_NE(rc, 0) << out;
  EXPECT_TRUE(contains(out, "--delta-unit")) << out;
}
