// `eval poses` as a library call (eval::evaluateScenePoses) on the tiny synthetic scene: against
// itself every error is 0; one object moved by 1 cm has ADD and MSSD of 10 mm; a can declared
// continuous and turned about its axis has MSSD 0 but ADD > 0; objects are matched by instance id.
#include <gtest/gtest.h>

#include "core/eval/scene_poses.h"
#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_library.h"
#include "tests/support/label_scene.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;
using test::LabelSceneTest;

eval::ScenePoseEvaluation evaluate(gpu::Context& ctx, const fs::path& gt, const fs::path& est) {
  eval::ScenePoseOptions o;
  o.gt_scene = gt.string();
  o.est_scene = est.string();
  return eval::evaluateScenePoses(ctx, o);
}

const eval::ObjectPoseErrors& find(const eval::ScenePoseEvaluation& r, const std::string& name) {
  for (const auto& o : r.objects)
    if (o.object == name) return o;
  throw std::runtime_error("no " + name);
}

TEST_F(LabelSceneTest, EvalPosesOfASceneAgainstItselfIsZero) {
  const eval::ScenePoseEvaluation r = evaluate(ctx(), scene_, scene_);
  ASSERT_EQ(r.objects.size(), 3u);
  EXPECT_TRUE(r.missing.empty() && r.extra.empty());
  EXPECT_EQ(r.end_frame - r.first_frame, 5);
  for (const auto& o : r.objects) {
    ASSERT_EQ(o.frames.size(), 5u) << o.object;
    EXPECT_EQ(o.add.max, 0.0) << o.object;
    EXPECT_EQ(o.add_s.max, 0.0) << o.object;
    EXPECT_EQ(o.mssd.max, 0.0) << o.object;
    EXPECT_EQ(o.te.max, 0.0) << o.object;
    EXPECT_LT(o.re_deg.max, 1e-5) << o.object;
    EXPECT_GT(o.mspd.count, 0u) << o.object << " is in view";
    EXPECT_EQ(o.mspd.max, 0.0) << o.object;
    EXPECT_EQ(o.vsd.count, o.mspd.count * 10) << "one VSD per tau and frame in view";
    EXPECT_EQ(o.vsd.max, 0.0) << o.object;
    EXPECT_GT(o.diameter, 0.05) << o.object;
  }
}

TEST_F(LabelSceneTest, EvalPosesOfAnObjectMovedByOneCentimetre) {
  const fs::path moved = variant("eval-moved", [](auto& objects) {
    objects[0].T_world_object.pretranslate(Eigen::Vector3d(0.006, 0.008, 0));  // 1 cm
  });
  const eval::ScenePoseEvaluation r = evaluate(ctx(), scene_, moved);
  const eval::ObjectPoseErrors& box = find(r, "003_cracker_box");
  EXPECT_NEAR(box.add.mean, 0.01, 1e-6);
  EXPECT_NEAR(box.add.max, 0.01, 1e-6);
  EXPECT_NEAR(box.mssd.mean, 0.01, 1e-6);
  EXPECT_NEAR(box.te.max, 0.01, 1e-6);
  EXPECT_LT(box.re_deg.max, 1e-5);
  EXPECT_GT(box.add_s.mean, 0.0);
  EXPECT_LE(box.add_s.mean, box.add.mean);
  EXPECT_GT(box.vsd.max, 0.0) << "the silhouette moved";
  for (const char* other : {"005_tomato_soup_can", "025_mug"}) EXPECT_LT(find(r, other).add.max, 1e-9) << other;
}

TEST_F(LabelSceneTest, EvalPosesOfAContinuousCanTurnedAboutItsAxis) {
  // The can's library entry says continuous (the default axis: z through the bounding box
  // centre); the estimate is the truth turned about that axis by a multiple of BOP's sampling
  // step, so the best symmetry matches it exactly.
  const auto objects = scene::loadObjects((scene_ / "objects.yaml").string());
  const Mesh can = mesh::loadMesh(objects[1].mesh_path);
  ASSERT_EQ(objects[1].object, "005_tomato_soup_can");
  const MeshBounds b = mesh::bounds(can);
  const Eigen::Vector3d centre = 0.5 * (b.min + b.max).cast<double>();
  const double angle = 26 * 2 * M_PI / std::ceil(M_PI / 0.01);  // about 30 degrees
  const Eigen::Isometry3d turn =
      Eigen::Translation3d(centre) * Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-centre);
  const auto turn_can = [&](std::vector<ObjectInstance>& objects) {
    objects[1].T_world_object = objects[1].T_world_object * turn;
  };
  const fs::path turned = variant("eval-turned", turn_can);
  const scene::Scene sc = scene::loadScene(turned.string());
  const mesh::ObjectLibrary original = mesh::ObjectLibrary::load(sc.path(sc.files.library));
  mesh::ObjectLibrary lib;
  for (ObjectClass c : original.objects()) {
    if (c.name == "005_tomato_soup_can") c.symmetry = Symmetry::Continuous;
    lib.add(c);
  }
  lib.save((turned / "library.yaml").string());
  scene::Scene edited = sc;
  edited.files.library = "library.yaml";
  scene::saveScene(edited);

  // The estimate's library is used where the ground truth's has none.
  const fs::path gt = variant("eval-turned-gt", [](auto&) {}, /*keep_library=*/false);
  const eval::ScenePoseEvaluation r = evaluate(ctx(), gt, turned);
  const eval::ObjectPoseErrors& e = find(r, "005_tomato_soup_can");
  EXPECT_EQ(e.symmetry_transforms, 315u);
  EXPECT_LT(e.mssd.max, 1e-9);
  EXPECT_LT(e.mspd.max, 1e-6);
  EXPECT_NEAR(e.re_deg.mean, angle * 180 / M_PI, 1e-6);
  EXPECT_GT(e.add.mean, 0.005) << "ADD does not know the symmetry";
  EXPECT_EQ(find(r, "003_cracker_box").symmetry_transforms, 1u);

  // Without the declaration the turn is an error like any other.
  const eval::ScenePoseEvaluation plain = evaluate(ctx(), gt, variant("eval-turned-plain", turn_can, false));
  EXPECT_GT(find(plain, "005_tomato_soup_can").mssd.max, 0.01);
  EXPECT_FALSE(plain.warnings.empty()) << "no library: a warning says so";
}

TEST_F(LabelSceneTest, EvalPosesMatchesByInstanceId) {
  const fs::path fewer = variant("eval-fewer", [](auto& objects) {
    objects.erase(objects.begin());
    objects.back().instance_id = 9;
  });
  const eval::ScenePoseEvaluation r = evaluate(ctx(), scene_, fewer);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].object, "005_tomato_soup_can");
  EXPECT_EQ(r.missing, (std::vector<std::string>{"003_cracker_box (instance 1)", "025_mug (instance 3)"}));
  EXPECT_EQ(r.extra, (std::vector<std::string>{"025_mug (instance 9)"}));

  const fs::path swapped =
      variant("eval-swapped", [](auto& objects) { std::swap(objects[0].instance_id, objects[1].instance_id); });
  try {
    evaluate(ctx(), scene_, swapped);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string expected = "objects.yaml: instance 1 is '005_tomato_soup_can', but '003_cracker_box' in ";
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
  const fs::path short_traj = variant("eval-short", [](auto&) {}, true, 3);
  try {
    evaluate(ctx(), scene_, short_traj);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.txt: no pose within 0.02 s of log frame 3"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vklabel
