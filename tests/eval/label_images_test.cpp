// Label image files for `eval labels`: 8- and 16-bit grey PNGs, folders paired by frame number
// (LabelFusion's images numbered from 1), scores summed over frames, and errors naming the file.
#include <gtest/gtest.h>

#include "core/eval/label_images.h"
#include "core/io/image_io.h"
#include "core/types/error.h"
#include "tests/support/test_support.h"

namespace vklabel {
namespace {

namespace fs = std::filesystem;

// 4x1 images: reference labels [1 1 2 0], prediction [1 2 2 2].
ImageU16 row(std::initializer_list<uint16_t> v) {
  ImageU16 img(int(v.size()), 1);
  std::copy(v.begin(), v.end(), img.data.begin());
  return img;
}
ImageGray8 gray(const ImageU16& img) {
  ImageGray8 g(img.width, img.height);
  for (size_t i = 0; i < img.data.size(); ++i) g.data[i] = uint8_t(img.data[i]);
  return g;
}

TEST(LabelImages, FoldersPairByFrameAndScoresSum) {
  const fs::path dir = test::freshOutputDir("eval_label_images");
  fs::create_directories(dir / "ref");
  fs::create_directories(dir / "pred" / "images");
  // Reference: synth's 16-bit gt/ (frames 0 and 1); prediction: LabelFusion's 8-bit images 1 and 2.
  io::writePngU16((dir / "ref" / "000000-class.png").string(), row({1, 1, 2, 0}));
  io::writePngU16((dir / "ref" / "000001-class.png").string(), row({1, 1, 1, 1}));
  io::writePngU16((dir / "ref" / "000000-instance.png").string(), row({5, 5, 5, 5}));
  io::writePngU16((dir / "ref" / "000007-class.png").string(), row({1, 1, 1, 1}));
  const fs::path pred = dir / "pred" / "images";
  io::writePngGray8((pred / "0000000001_labels.png").string(), gray(row({1, 2, 2, 2})));
  io::writePngGray8((pred / "0000000002_labels.png").string(), gray(row({1, 1, 1, 1})));
  io::writePngRgb8((pred / "0000000001_color_labels.png").string(), ImageRgb8(4, 1));  // not a label image

  const eval::LabelEvaluation r = eval::evaluateLabels(pred.string(), (dir / "ref").string(), eval::LabelKind::Class);
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[0].frame, 0);
  EXPECT_EQ(r.only_reference, std::vector<int>{7});
  EXPECT_TRUE(r.only_predicted.empty());
  // Frame 0: label 1 predicted {0}, reference {0, 1}: IoU 1/2, precision 1, recall 1/2; label 2
  // predicted {1, 2, 3}, reference {2}: IoU 1/3, precision 1/3, recall 1.
  ASSERT_EQ(r.frames[0].scores.size(), 2u);
  EXPECT_DOUBLE_EQ(r.frames[0].scores[0].iou, 0.5);
  EXPECT_DOUBLE_EQ(r.frames[0].scores[0].precision, 1.0);
  EXPECT_DOUBLE_EQ(r.frames[0].scores[1].iou, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.frames[0].scores[1].recall, 1.0);
  // Overall, label 1: predicted 1 + 4, reference 2 + 4, both 1 + 4: IoU 5/6.
  ASSERT_EQ(r.overall.size(), 2u);
  EXPECT_EQ(r.overall[0].predicted, 5u);
  EXPECT_EQ(r.overall[0].reference, 6u);
  EXPECT_DOUBLE_EQ(r.overall[0].iou, 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.overall[0].precision, 1.0);
  EXPECT_DOUBLE_EQ(r.overall[1].iou, 1.0 / 3.0);

  // Instance ids: only -instance.png files count.
  const auto inst = eval::findLabelImages((dir / "ref").string(), eval::LabelKind::Instance);
  ASSERT_EQ(inst.size(), 1u);
  EXPECT_EQ(inst.begin()->first, 0);
  // Two single files are one pair, whatever their numbers.
  const eval::LabelEvaluation one = eval::evaluateLabels(
      (pred / "0000000002_labels.png").string(), (dir / "ref" / "000007-class.png").string(), eval::LabelKind::Class);
  ASSERT_EQ(one.overall.size(), 1u);
  EXPECT_EQ(one.overall[0].iou, 1.0);
}

TEST(LabelImages, ErrorsNameTheFile) {
  const fs::path dir = test::freshOutputDir("eval_label_images_bad");
  io::writePngRgb8((dir / "000000-label.png").string(), ImageRgb8(4, 1));
  io::writePngU16((dir / "000000-class.png").string(), ImageU16(3, 1));
  io::writePngU16((dir / "000001-class.png").string(), ImageU16(4, 1));
  const auto expectError = [](const std::function<void()>& f, const std::string& part) {
    try {
      f();
      ADD_FAILURE() << "no error, expected " << part;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError([&] { eval::readLabelImage((dir / "000000-label.png").string()); },
              "000000-label.png: a label image must be a grey PNG of 8 or 16 bits (this one has colour type 2");
  const auto kClass = eval::LabelKind::Class;
  const std::string small = (dir / "000000-class.png").string(), large = (dir / "000001-class.png").string();
  expectError([&] { eval::evaluateLabels(small, large, kClass); }, "000000-class.png is 3x1 but its reference");
  expectError([&] { eval::findLabelImages((dir / "nope").string(), kClass); }, "no such label image or folder");
  expectError([&] { eval::findLabelImages(dir.string(), eval::LabelKind::Instance); },
              "no label images (NNNNNN-instance.png)");
}

}  // namespace
}  // namespace vklabel
