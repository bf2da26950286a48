// `vklabel eval ate|rpe|poses|labels` end to end: printed numbers, --plot PNG, --json, and
// one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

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
  VKLABEL_REQUIRE_DATA(gt, "tum-trajectories/freiburg1_xyz-groundtruth.txt");
  VKLABEL_REQUIRE_DATA(est, "tum-trajectories/freiburg1_xyz-rgbdslam.txt");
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
  VKLABEL_REQUIRE_DATA(gt, "tum-trajectories/freiburg1_xyz-groundtruth.txt");
  VKLABEL_REQUIRE_DATA(est, "tum-trajectories/freiburg1_xyz-rgbdslam.txt");
  VKLABEL_REQUIRE_DATA(seven, "7scenes-redkitchen-seq01");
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

// Issue #27: an error too large for a double (an estimate 1e200 m away) was written as bare
// `inf` / `-nan`, which is not JSON; it is written as null.
TEST(EvalCli, NonFiniteNumbersAreWrittenAsJsonNull) {
  const fs::path dir = test::freshOutputDir("eval_cli_non_finite");
  std::ofstream(dir / "gt.txt") << "0.0 0 0 0 0 0 0 1\n1.0 1 0 0 0 0 0 1\n2.0 0 1 0 0 0 0 1\n";
  std::ofstream(dir / "est.txt") << "0.0 0 0 0 0 0 0 1\n1.0 1e200 0 0 0 0 0 1\n2.0 0 1 0 0 0 0 1\n";
  const fs::path json_path = dir / "rpe.json";
  std::string out;
  const int rc = test::runCommand(test::vklabelBinary() + " eval rpe '" + (dir / "gt.txt").string() + "' '" +
                                      (dir / "est.txt").string() + "' --json '" + json_path.string() + "'",
                                  &out);
  ASSERT_EQ(rc, 0) << out;
  const std::string text = readText(json_path);
  for (const char* bare : {": inf", ": -inf", ": nan", ": -nan"}) EXPECT_FALSE(contains(text, bare)) << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_TRUE(j["translation_m"]["rmse"].is_null()) << text;
  EXPECT_EQ(j["translation_m"]["count"], 2) << text;
}

TEST(EvalCli, LabelsOfTheYcbVideoFrameAgainstItself) {
  VKLABEL_REQUIRE_DATA(label, "ycbv-frames/000001-label.png");
  const fs::path json_path = test::freshOutputDir("eval_cli_labels") / "labels.json";
  std::string out;
  // The file against the folder it lies in: paired as frame 1.
  const int rc = test::runCommand(test::vklabelBinary() + " eval labels '" + label.string() + "' '" +
                                      label.parent_path().string() + "' --json '" + json_path.string() + "'",
                                  &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(contains(out, "frames        1 in both")) << out;
  const nlohmann::json j = nlohmann::json::parse(readText(json_path));
  // The frame shows 3 objects (000001-meta.json); each scores 1.
  ASSERT_EQ(j.at("overall").size(), 3u) << out;
  for (const auto& s : j.at("overall")) {
    EXPECT_EQ(s.at("iou").get<double>(), 1.0) << s.dump();
    EXPECT_EQ(s.at("precision").get<double>(), 1.0);
    EXPECT_EQ(s.at("recall").get<double>(), 1.0);
    EXPECT_GT(s.at("reference_px").get<int>(), 100);
  }
  ASSERT_EQ(j.at("frames").size(), 1u);
  EXPECT_EQ(j.at("frames")[0].at("frame").get<int>(), 1);
  EXPECT_TRUE(contains(out, "1.0000     1.0000   1.0000")) << out;

  const int bad = test::runCommand(test::vklabelBinary() + " eval labels '" + label.string() + "' '" +
                                       test::dataPath("ycbv-frames/000001-color.png").string() + "'",
                                   &out);
  EXPECT_EQ(bad, 1) << out;
  EXPECT_TRUE(contains(out, "000001-color.png: a label image must be a grey PNG")) << out;
}

TEST(EvalCli, PosesOfASynthSceneAgainstItself) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const fs::path dir = test::freshOutputDir("eval_cli_poses");
  std::string out;
  int rc = test::runCommand(test::vklabelOnTestDevice() + " synth '" + (dir / "gt").string() + "' --models '" +
                                models.string() + "' --frames 3 --width 80 --height 60 --objects 025_mug",
                            &out);
  ASSERT_EQ(rc, 0) << out;
  const fs::path json_path = dir / "poses.json";
  rc = test::runCommand(test::vklabelOnTestDevice() + " eval poses '" + (dir / "gt").string() + "' '" +
                            (dir / "gt").string() + "' --frames 1:3 --json '" + json_path.string() + "'",
                        &out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(contains(out, "frames        1:3 (2)")) << out;
  EXPECT_TRUE(contains(out, "objects matched by instance id: 1")) << out;
  EXPECT_TRUE(contains(out, "025_mug                     1     1     0.000     0.000     0.000")) << out;
  const nlohmann::json j = nlohmann::json::parse(readText(json_path));
  ASSERT_EQ(j.at("objects").size(), 1u);
  const auto& mug = j.at("objects")[0];
  EXPECT_EQ(mug.at("add_m").at("max").get<double>(), 0.0);
  ASSERT_EQ(mug.at("frames").size(), 2u);
  EXPECT_EQ(mug.at("frames")[0].at("frame").get<int>(), 1);
  EXPECT_EQ(j.at("vsd_taus").size(), 10u);

  rc = test::runCommand(test::vklabelOnTestDevice() + " eval poses '" + (dir / "gt").string() + "' '" +
                            (dir / "gt").string() + "' --frames 2:9",
                        &out);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_TRUE(contains(out, "--frames 2:9 is outside the 3 frames of")) << out;
}
