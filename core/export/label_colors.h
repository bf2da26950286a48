#pragma once
// The label palette: LabelFusion's _color_labels.png, and the GUI's label review, which shows the
// same colours.
#include <array>
#include <cstdint>

#include "core/types/image.h"

namespace vklabel::exporters {

// Colour overlay of labels on the camera image (LabelFusion's _color_labels.png, here blended
// half and half over the RGB image so a person sees both). Colours come from a fixed palette by id.
ImageRgb8 colorLabels(const ImageU16& ids, const ImageRgb8* rgb = nullptr);
// The palette colour used for id (0 = black).
std::array<uint8_t, 3> labelColor(uint32_t id);

}  // namespace vklabel::exporters
