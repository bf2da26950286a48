// The label rasteriser on real data: the three objects of YCB-Video frame 000001 rendered at their
// ground-truth poses, each google_16k mesh composed with its mesh -> YCB-Video transform found by
// align::alignMeshToPoints, the frame's depth as sensor depth (occlusion by unmodelled things),
// compared with the dataset's label image: IoU >= 0.99 per object (eval::labelScores, what
// `vklabel eval labels` reports).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/align/mesh_to_points.h"
#include "core/eval/label_metrics.h"
#include "core/io/image_io.h"
#include "core/mesh/mesh_io.h"
#include "core/render/label_renderer.h"
#include "tests/support/align_test_util.h"
#include "tests/support/gpu_fixture.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

using LabelRenderRealTest = test::GpuTest;

TEST_F(LabelRenderRealTest, MatchesTheYcbVideoLabels) {
  VKLABEL_REQUIRE_DATA(frames, "ycbv-frames");
  VKLABEL_REQUIRE_DATA(models, "ycb-models");
  const test::YcbvFrame f = test::loadYcbvFrame(frames, "000001");
  const ImageGray8 truth = io::readPngGray8((frames / "000001-label.png").string());
  render::LabelRenderer renderer(ctx(), {.intrinsics = f.frame.intrinsics});
  std::vector<render::RenderItem> items;
  for (const test::YcbvObject& o : f.objects) {
    const Mesh mesh = mesh::loadMesh((models / o.name / "textured.obj").string());
    const align::MeshToPointsFit fit =
        align::alignMeshToPoints(mesh, test::readXyz(frames / "points" / (o.name + ".xyz")));
    items.push_back({renderer.addMesh(mesh), o.T_camera_object * fit.T_points_mesh, uint16_t(o.class_id),
                     uint16_t(items.size() + 1)});
  }
  const LabelFrame out = renderer.renderOne(Eigen::Isometry3d::Identity(), items, &f.frame.depth, false);
  ASSERT_EQ(out.class_ids.width, truth.width);
  ImageU16 reference(truth.width, truth.height);
  std::copy(truth.data.begin(), truth.data.end(), reference.data.begin());
  const std::vector<eval::LabelScore> scores = eval::labelScores(out.class_ids, reference);
  for (const test::YcbvObject& o : f.objects) {
    const auto s = std::find_if(scores.begin(), scores.end(), [&](const eval::LabelScore& x) { return x.label == o.class_id; });
    ASSERT_NE(s, scores.end()) << o.name << " is in neither label image";
    std::printf("%-18s class %2d: IoU %.3f, precision %.3f, recall %.3f (%zu pixels in the label image)\n",
                o.name.c_str(), o.class_id, s->iou, s->precision, s->recall, s->reference);
    EXPECT_GE(s->iou, 0.99) << o.name;
  }
}

}  // namespace
}  // namespace vklabel
