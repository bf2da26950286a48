#include "core/eval/label_metrics.h"

#include <map>

#include "core/types/error.h"

namespace vklabel::eval {

namespace {

// IoU, precision and recall from the pixel counts, sorted by label.
std::vector<LabelScore> ratios(std::map<int, LabelScore>& by_label) {
  std::vector<LabelScore> scores;
  for (auto& [label, s] : by_label) {
    const size_t uni = s.predicted + s.reference - s.intersection;
    s.iou = uni ? double(s.intersection) / double(uni) : 0.0;
    s.precision = s.predicted ? double(s.intersection) / double(s.predicted) : 0.0;
    s.recall = s.reference ? double(s.intersection) / double(s.reference) : 0.0;
    scores.push_back(s);
  }
  return scores;
}

}  // namespace

std::vector<LabelScore> labelScores(const ImageU16& predicted, const ImageU16& reference) {
  VKL_CHECK(predicted.width == reference.width && predicted.height == reference.height)
      << "label images differ in size: " << predicted.width << "x" << predicted.height << " against a "
      << reference.width << "x" << reference.height << " reference";
  std::map<int, LabelScore> by_label;
  const auto entry = [&by_label](int label) -> LabelScore& {
    LabelScore& s = by_label[label];
    s.label = label;
    return s;
  };
  for (size_t i = 0; i < predicted.data.size(); ++i) {
    const int p = predicted.data[i], r = reference.data[i];
    if (p) ++entry(p).predicted;
    if (r) ++entry(r).reference;
    if (p && p == r) ++entry(p).intersection;
  }
  return ratios(by_label);
}

std::vector<LabelScore> sumScores(const std::vector<std::vector<LabelScore>>& per_image) {
  std::map<int, LabelScore> by_label;
  for (const auto& image : per_image)
    for (const LabelScore& s : image) {
      LabelScore& sum = by_label[s.label];
      sum.label = s.label;
      sum.predicted += s.predicted;
      sum.reference += s.reference;
      sum.intersection += s.intersection;
    }
  return ratios(by_label);
}

}  // namespace vklabel::eval
