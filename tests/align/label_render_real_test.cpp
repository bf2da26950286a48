// The label rasteriser on real data: the three objects of YCB-Video frame 000001 rendered at their
// ground-truth poses, each google_16k mesh composed with its mesh -> YCB-Video transform found by
// align::alignMeshToPoints, the frame's depth as sensor depth (occlusion by unmodelled things),
// compared with the dataset's label image: IoU >= 0.9 per object.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/align/mesh_to_points.h"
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
  const auto frames = test::dataPath("ycbv-frames"), models = test::dataPath("ycb-models");
  if (frames.empty() || models.empty()) GTEST_SKIP() << "needs ../shared/data/ycbv-frames and ycb-models";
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
  for (const test::YcbvObject& o : f.objects) {
    size_t inter = 0, uni = 0;
    for (size_t i = 0; i < truth.data.size(); ++i) {
      const bool a = out.class_ids.data[i] == o.class_id, b = truth.data[i] == o.class_id;
      inter += a && b;
      uni += a || b;
    }
    const double iou = uni ? double(inter) / double(uni) : 0.0;
    std::printf("%-18s class %2d: IoU %.3f (%zu pixels in the label image)\n", o.name.c_str(), o.class_id, iou,
                size_t(std::count(truth.data.begin(), truth.data.end(), uint8_t(o.class_id))));
    EXPECT_GE(iou, 0.9) << o.name;
  }
}

}  // namespace
}  // namespace vklabel
