// The cut-out against the truth: `vklabel synth`'s layout of YCB meshes on a table, merged into one
// scene mesh; each object cut out again must match its true mesh (symmetric Chamfer mean <= 2 mm,
// the bar of issue #24 for a scanned object) with its frame at the true bottom centre.
#include <gtest/gtest.h>

#include <chrono>

#include "core/mesh/geometry.h"
#include "core/mesh/mesh_io.h"
#include "core/mesh/object_cutout.h"
#include "core/synth/synth.h"
#include "tests/mesh/cutout_test_util.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

TEST(ObjectCutoutSynth, YcbObjectsOnTheTableComeBackAsTheirTrueMeshes) {
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  // A box, a bottle, a mug (handle, recessed bottom) and a bowl (ring foot).
  const std::vector<std::string> names = {"003_cracker_box", "006_mustard_bottle", "025_mug", "024_bowl"};
  std::vector<Mesh> meshes;
  for (const std::string& n : names) meshes.push_back(mesh::loadMesh((models / n / "textured.obj").string()));
  std::vector<const Mesh*> pointers;
  for (const Mesh& m : meshes) pointers.push_back(&m);
  synth::SynthConfig config;
  config.objects = names;
  config.frames = 1;
  config.seed = 3;
  const synth::SynthLayout layout = synth::makeLayout(config, pointers);
  Mesh scene;
  scene.name = "synth scene";
  test::appendMesh(scene, test::tableGrid(0.5f, 50), layout.T_world_table);
  for (size_t k = 0; k < meshes.size(); ++k) test::appendMesh(scene, meshes[k], layout.objects[k].T_world_object);
  std::printf("scene mesh: %zu triangles\n", scene.triangles.size());

  const Eigen::Isometry3d T_table_world = layout.T_world_table.inverse();
  for (size_t k = 0; k < meshes.size(); ++k) {
    SCOPED_TRACE(names[k]);
    // The true mesh on the table, and a click on its top with a radius that holds its footprint.
    const Mesh truth_table = test::transformed(meshes[k], T_table_world * layout.objects[k].T_world_object);
    const MeshBounds b = mesh::bounds(truth_table);
    const Eigen::Vector3d centre = (0.5 * (b.min + b.max)).cast<double>();
    mesh::CutoutCrop crop;
    crop.click_world = layout.T_world_table * Eigen::Vector3d(centre.x(), centre.y(), b.max.z());
    crop.radius_m = 0.5 * b.extent().head<2>().norm() + 0.01;
    const auto start = std::chrono::steady_clock::now();
    const mesh::ObjectCutout cut = mesh::cutOutObject(scene, layout.T_world_table, crop);
    const double cut_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    for (const std::string& w : cut.warnings) ADD_FAILURE() << w;

    const Eigen::Isometry3d T_table_object = T_table_world * cut.T_world_object;
    // The footprint is measured above the clearance, where rounded bottom edges are a little inside.
    EXPECT_LT((T_table_object.translation() - Eigen::Vector3d(centre.x(), centre.y(), 0.0)).norm(), 1e-3);
    EXPECT_NEAR(mesh::bounds(cut.mesh).min.z(), 0.0f, 1e-6f);
    EXPECT_EQ(test::openEdgesBelow(cut.mesh, 0.001f), 0u) << "the bottom is open";
    EXPECT_LE(cut.mesh.triangles.size(), mesh::SimplifyOptions{}.target_triangles);

    const Mesh truth_object = test::transformed(truth_table, T_table_object.inverse());
    const double to_truth = test::meanDistance(cut.mesh, truth_object, 0.002);
    const double from_truth = test::meanDistance(truth_object, cut.mesh, 0.002);
    // The bowl's (and less so the mug's) bottom is a shallow dome below the clearance, which the
    // flat cap replaces: no scan sees a bottom, so it is measured on the truth above the table too.
    const float clearance = float(mesh::CutoutOptions{}.table_clearance_m);
    const double from_seen_truth = test::meanDistance(truth_object, cut.mesh, 0.002, clearance);
    std::printf("%-20s %.0f ms, %6zu triangles (%zu before), %zu parts dropped, %zu bottom loops, chamfer %.3f / "
                "%.3f mm (truth above %.0f mm: %.3f mm)\n",
                names[k].c_str(), cut_ms, cut.mesh.triangles.size(), cut.triangles_before_simplify, cut.dropped_parts,
                cut.bottom_loops, 1e3 * to_truth, 1e3 * from_truth, 1e3 * clearance, 1e3 * from_seen_truth);
    EXPECT_LE(to_truth, 0.002);
    EXPECT_LE(0.5 * (to_truth + from_seen_truth), 0.002);
    if (names[k] != "024_bowl") {
      EXPECT_LE(0.5 * (to_truth + from_truth), 0.002);
    }

    // Simplified to 2000 triangles (a seventh), the shape holds within the same bar.
    mesh::CutoutOptions small;
    small.simplify->target_triangles = 2000;
    const mesh::ObjectCutout cut_small = mesh::cutOutObject(scene, layout.T_world_table, crop, small);
    EXPECT_LE(cut_small.mesh.triangles.size(), 2000u);
    EXPECT_EQ(test::openEdgesBelow(cut_small.mesh, 0.001f), 0u) << "the simplified bottom is open";
    const Mesh truth_small = test::transformed(truth_table, (T_table_world * cut_small.T_world_object).inverse());
    const double small_to = test::meanDistance(cut_small.mesh, truth_small, 0.002);
    const double small_from = test::meanDistance(truth_small, cut_small.mesh, 0.002, clearance);
    std::printf("%-20s at %zu triangles (error %.2f mm): chamfer %.3f / %.3f mm (truth above %.0f mm)\n", "",
                cut_small.mesh.triangles.size(), 1e3 * cut_small.simplify_error_m, 1e3 * small_to, 1e3 * small_from,
                1e3 * clearance);
    EXPECT_LE(0.5 * (small_to + small_from), 0.002);
  }
}

}  // namespace
}  // namespace vklabel
