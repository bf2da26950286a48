#pragma once
// Frame-level operations used by several stages.
#include "core/types/frame.h"

namespace vklabel::io {

// Downsamples by an integer factor: depth takes the mean of the valid depths of each block when
// they agree within 3 cm (else the nearest), colour the block mean; intrinsics follow
// Intrinsics::scaled (pixel centres stay at integers). factor 1 returns the frame unchanged
// (moved, not copied, when passed an rvalue: a log's frame per fused frame).
Frame downsampleFrame(Frame frame, int factor);

}  // namespace vklabel::io
