#pragma once
// Per-object scores of a label image against a reference label image (a dataset's label PNG, a
// synthetic scene's ground truth): intersection over union, precision and recall per label.
#include <cstddef>
#include <vector>

#include "core/types/image.h"

namespace vklabel::eval {

struct LabelScore {
  int label = 0;
  size_t predicted = 0;     // pixels with this label in the evaluated image
  size_t reference = 0;     // ... in the reference
  size_t intersection = 0;  // ... in both
  double iou = 0;           // intersection / union (0 when the label is in neither)
  double precision = 0;     // intersection / predicted (0 when nothing is predicted)
  double recall = 0;        // intersection / reference (0 when the reference has none)
};

// One score per label other than 0 (background) present in either image, sorted by label.
// Throws vklabel::Error when the sizes differ.
std::vector<LabelScore> labelScores(const ImageU16& predicted, const ImageU16& reference);

// Scores of several images taken together: the pixel counts of each label summed, the ratios
// recomputed from the sums (so large views weigh more, as one image of all frames would).
std::vector<LabelScore> sumScores(const std::vector<std::vector<LabelScore>>& per_image);

}  // namespace vklabel::eval
