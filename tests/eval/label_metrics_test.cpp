#include "core/eval/label_metrics.h"

#include <gtest/gtest.h>

#include "core/types/error.h"

namespace vklabel::eval {
namespace {

ImageU16 image(int w, int h, std::vector<uint16_t> values) {
  ImageU16 im(w, h);
  im.data = std::move(values);
  return im;
}

TEST(LabelMetrics, CountsEachLabelByHand) {
  // Label 1: predicted at 3 pixels, in the reference at 2, both at 2 -> IoU 2/3, precision 2/3,
  // recall 1. Label 2: only in the reference (1 pixel). Label 3: only predicted (1 pixel).
  const ImageU16 predicted = image(3, 2, {1, 1, 1, 0, 3, 0});
  const ImageU16 reference = image(3, 2, {1, 1, 0, 2, 0, 0});
  const std::vector<LabelScore> s = labelScores(predicted, reference);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].label, 1);
  EXPECT_EQ(s[0].predicted, 3u);
  EXPECT_EQ(s[0].reference, 2u);
  EXPECT_EQ(s[0].intersection, 2u);
  EXPECT_DOUBLE_EQ(s[0].iou, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s[0].precision, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s[0].recall, 1.0);
  EXPECT_EQ(s[1].label, 2);
  EXPECT_DOUBLE_EQ(s[1].iou, 0.0);
  EXPECT_DOUBLE_EQ(s[1].precision, 0.0);
  EXPECT_DOUBLE_EQ(s[1].recall, 0.0);
  EXPECT_EQ(s[2].label, 3);
  EXPECT_EQ(s[2].predicted, 1u);
  EXPECT_EQ(s[2].reference, 0u);
}

TEST(LabelMetrics, IdenticalImagesScoreOne) {
  const ImageU16 a = image(2, 2, {0, 7, 7, 9});
  for (const LabelScore& s : labelScores(a, a)) {
    EXPECT_DOUBLE_EQ(s.iou, 1.0);
    EXPECT_DOUBLE_EQ(s.precision, 1.0);
    EXPECT_DOUBLE_EQ(s.recall, 1.0);
  }
}

TEST(LabelMetrics, SizeMismatchIsAClearError) {
  EXPECT_THROW(labelScores(ImageU16(2, 2), ImageU16(2, 3)), Error);
}

}  // namespace
}  // namespace vklabel::eval
