#pragma once
// What the label rasteriser gives for one frame, and what the exporters write from it.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/types/image.h"

namespace vklabel {

// Boxes are [x, y, width, height] in image pixels with width = max_x - min_x, as
// bop_toolkit's misc.calc_2d_bbox; [-1, -1, -1, -1] when empty. bbox_obj may extend beyond
// the image (it is measured on the enlarged canvas).
struct ObjectLabel {
  uint16_t class_id = 0;
  uint16_t instance_id = 0;
  Eigen::Isometry3d T_camera_object = Eigen::Isometry3d::Identity();
  uint32_t px_count_all = 0;    // amodal, on the enlarged canvas (== px_count_image without it)
  uint32_t px_count_image = 0;  // amodal, inside the image
  uint32_t px_count_valid = 0;  // amodal inside the image with valid sensor depth
  uint32_t px_count_visib = 0;  // visible
  double visib_fract = 0.0;     // px_count_visib / px_count_all (0 when px_count_all = 0)
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};
  std::array<int, 4> bbox_visib{-1, -1, -1, -1};
  ImageGray8 mask;        // amodal silhouette inside the image, 0/1 (empty unless masks requested)
  ImageGray8 mask_visib;  // visible mask, 0/1
};

struct LabelFrame {
  ImageU16 class_ids;     // 0 = background
  ImageU16 instance_ids;  // 0 = background
  ImageF32 depth;         // rendered depth of the nearest object, metres, 0 = none
  std::vector<ObjectLabel> objects;  // in the order the objects were drawn (render::RenderItem order)
};

}  // namespace vklabel
