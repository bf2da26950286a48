#pragma once
// Options of vklabel-annotate's annotation workflow (the command line's, and the tests').
#include "core/align/cloud.h"

namespace vklabel::gui {

struct AnnotatorOptions {
  align::SceneCloudOptions cloud;
  // Splat radius of clouds without per-point radii (a map.ply has them): surfels of a
  // merged-frame cloud (3 mm voxels) cover the surface.
  float splat_radius_m = 0.0025f;
  // Nudge steps of the arrow, page and Q / E keys.
  double nudge_m = 0.005;
  double nudge_deg = 5.0;
  // map.ply's confidence of stable surfels, marked by the confidence view (`vklabel fuse
  // --confidence`, ElasticFusion's 10).
  float stable_confidence = 10.0f;
};

}  // namespace vklabel::gui
