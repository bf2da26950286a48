#pragma once
// Label images on disk for `vklabel eval labels`: one PNG, or a folder of them paired by frame.
// Read as class (or instance) ids: 8-bit grey (YCB-Video `-label.png`, LabelFusion `_labels.png`)
// or 16-bit grey (our `-class.png` / `-instance.png`, synth's gt/).
#include <map>
#include <string>
#include <vector>

#include "core/eval/label_metrics.h"
#include "core/types/image.h"

namespace vklabel::eval {

// A grey PNG of 8 or 16 bits as ids; throws naming the file when it is colour or another depth.
ImageU16 readLabelImage(const std::string& path);

enum class LabelKind { Class, Instance };

// The label images of a folder by log frame index, from the file names:
//   NNNNNN-label.png (YCB-Video), NNNNNN-class.png (synth gt/, class kind),
//   NNNNNN-instance.png (instance kind), NNNNNNNNNN_labels.png (LabelFusion, numbered from 1:
//   log frame i is image i + 1, so it maps to frame N - 1).
// A single file is a one-image set, at the frame its name gives (else 0). Throws when nothing
// matches.
std::map<int, std::string> findLabelImages(const std::string& path, LabelKind kind);

struct FrameLabelScores {
  int frame = 0;
  std::string predicted, reference;  // files
  std::vector<LabelScore> scores;
};

struct LabelEvaluation {
  std::vector<FrameLabelScores> frames;  // frames in both sets, in order
  std::vector<LabelScore> overall;       // sumScores over the frames
  std::vector<int> only_predicted, only_reference;  // frames without a partner
};

// Throws when the two sets share no frame or a pair differs in size (naming both files).
LabelEvaluation evaluateLabels(const std::string& predicted, const std::string& reference, LabelKind kind);

}  // namespace vklabel::eval
