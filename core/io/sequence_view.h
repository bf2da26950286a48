#pragma once
// A log played in another order: frames repeated, reversed or skipped, without copying files.
// Loop-closure benchmarks build real loops with ground truth from a straight log this way (a walk
// there and back, a jump back, a kidnap).
#include <memory>
#include <string>
#include <vector>

#include "core/io/frame_source.h"

namespace vklabel::io {

// Frame k of the view is frame frames[k] of `base`, with index k and timestamp k / fps (so time
// runs forward at the sensor's rate whatever the order); its ground truth, when `base` has it, is
// base's pose of frames[k] at that timestamp. Throws when a frame is out of range or fps <= 0.
std::unique_ptr<FrameSource> sequenceView(std::unique_ptr<FrameSource> base, std::vector<size_t> frames,
                                          double fps = 30.0);

// "0-499,499-0" -> 0, 1, ..., 499, 499, ..., 0: comma-separated ranges A-B (inclusive, descending
// when A > B) or single frames A. Throws naming the malformed item and the expected form.
std::vector<size_t> parseFrameList(const std::string& text);

}  // namespace vklabel::io
