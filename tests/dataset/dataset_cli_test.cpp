// `vklabel dataset build` and `vklabel stats` as a user runs them on three synthetic scenes: the
// merged layout, unique COCO ids, resume, and errors naming the manifest line.
#include <nlohmann/json.hpp>

#include "tests/dataset/cli_scenes.h"

namespace vklabel::test {
namespace {

using nlohmann::json;

json readJson(const fs::path& p) { return json::parse(readText(p)); }

TEST(DatasetCli, BuildsOneDatasetAndResumes) {
  const fs::path dir = cliScenes("dataset-cli");
  if (dir.empty()) GTEST_SKIP() << missingDataReason("ycb-models");
  const std::string manifest = quoted(dir / "manifest.yaml");
  int rc = 0;
  std::string out = runVklabel("dataset build " + manifest, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("3 scenes added, 0 replaced, 0 kept; 3 objects; 9 frames rendered"), std::string::npos) << out;
  const fs::path ds = dir / "dataset";
  const char* names[] = {"kitchen", "office", "lab"};
  const char* splits[] = {"train", "val", "test"};
  std::set<long long> image_ids;
  for (int k = 0; k < 3; ++k) {
    const fs::path scene = ds / splits[k] / ("00000" + std::to_string(k));
    for (const char* f : {"scene_gt.json", "scene_gt_info.json", "scene_camera.json", "rgb/000002.png",
                          "depth/000000.png", "mask/000001_000001.png", "mask_visib/000002_000000.png"})
      EXPECT_TRUE(fs::exists(scene / f)) << scene / f;
    EXPECT_TRUE(fs::exists(ds / "labelfusion/logs" / names[k] / "images/0000000003_poses.yaml"));
    EXPECT_TRUE(fs::exists(ds / "labelfusion/logs" / names[k] / "registration_result.yaml"));
    const json coco = readJson(ds / (std::string("coco_") + splits[k] + ".json"));
    ASSERT_EQ(coco["images"].size(), 3u);
    std::set<int> annotation_ids;
    for (const json& im : coco["images"]) {
      EXPECT_TRUE(image_ids.insert(im["id"].get<long long>()).second) << "image id repeats: " << im;
      EXPECT_TRUE(fs::exists(ds / im["file_name"].get<std::string>())) << im;
    }
    for (const json& a : coco["annotations"]) EXPECT_TRUE(annotation_ids.insert(a["id"].get<int>()).second) << a;
    EXPECT_EQ(coco["categories"].size(), 3u) << "one category list over the scenes";
  }
  const json info = readJson(ds / "models/models_info.json");
  EXPECT_EQ(info.size(), 3u);
  for (const auto& [id, entry] : info.items()) EXPECT_TRUE(fs::exists(ds / "models" / ("obj_" + std::string(6 - id.size(), '0') + id + ".ply"))) << id;
  for (const char* f : {"camera.json", "dataset_info.md", "test_targets_bop19.json"}) EXPECT_TRUE(fs::exists(ds / f));
  EXPECT_FALSE(readJson(ds / "test_targets_bop19.json").empty());

  // Resume: everything kept; a dataset file lost replaces its scene only.
  out = runVklabel("dataset build " + manifest + " --no-render", &rc);
  EXPECT_NE(out.find("0 scenes added, 0 replaced, 3 kept"), std::string::npos) << out;
  fs::remove(ds / "test/000002/rgb/000001.png");
  out = runVklabel("dataset build " + manifest + " --no-render", &rc);
  EXPECT_NE(out.find("0 scenes added, 1 replaced, 2 kept"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(ds / "test/000002/rgb/000001.png"));

  // A scene whose labels lost a frame: refused with --no-render, rendered again without it.
  const fs::path lost = dir / "office/labels/bop/train/000000/mask/000001_000000.png";
  fs::remove(lost);
  out = runVklabel("dataset build " + manifest + " --no-render", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("manifest.yaml:5: scene 'office': frame 1 is incomplete: " + lost.string() + " is missing; run "
                     "'vklabel render " + (dir / "office").string() + "'"),
            std::string::npos)
      << out;
  out = runVklabel("dataset build " + manifest, &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("1 frames rendered"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(lost));

  // Bad manifests name the line.
  std::ofstream(dir / "bad.yaml") << "scenes:\n  - path: kitchen\n    split: train\n  - path: nowhere\n    split: val\n";
  out = runVklabel("dataset build '" + (dir / "bad.yaml").string() + "' -o '" + (dir / "bad").string() + "'", &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("bad.yaml:4: scene 'nowhere': scene folder"), std::string::npos) << out;

  // Stats of the dataset.
  out = runVklabel("stats '" + ds.string() + "' --json --montage '" + (dir / "montage.png").string() + "' --plots '" +
                    (dir / "plots").string() + "'",
                &rc);
  ASSERT_EQ(rc, 0) << out;
  // stdout's JSON, with the lines stderr wrote before or after it
  const json stats = json::parse(out.substr(out.find('{'), out.rfind('}') + 1 - out.find('{')));
  EXPECT_EQ(stats["images"], 9);
  EXPECT_EQ(stats["splits"].size(), 3u);
  int annotations = 0;
  for (const char* split : splits) annotations += int(readJson(ds / (std::string("coco_") + split + ".json"))["annotations"].size());
  EXPECT_EQ(stats["instances"], annotations) << "every visible instance is a COCO annotation";
  ASSERT_EQ(stats["objects"].size(), 3u);
  EXPECT_EQ(stats["objects"][0]["name"], "003_cracker_box");
  int histogram = 0;
  for (const json& v : stats["visibility_histogram"]) histogram += v.get<int>();
  EXPECT_EQ(histogram, annotations);
  for (const char* f : {"montage.png", "plots/instances_per_object.png", "plots/visibility.png"})
    EXPECT_GT(fs::file_size(dir / f), 1000u) << f;
  out = runVklabel("stats '" + ds.string() + "'", &rc);
  EXPECT_NE(out.find("003_cracker_box"), std::string::npos) << out;
  out = runVklabel("stats '" + dir.string() + "'", &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_NE(out.find("not a BOP dataset"), std::string::npos) << out;
}

}  // namespace
}  // namespace vklabel::test
