#pragma once
// CPU ray caster over triangle meshes: the independent reference the rasteriser, the synthetic
// generator and the fusion tests are checked against. Rays go through pixel centres (integer
// coordinates, docs/conventions.md); depth is camera z in metres.
#include <Eigen/Geometry>
#include <vector>

#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/synth/synth.h"
#include "core/types/mesh.h"

namespace vklabel::test {

struct RaycastObject {
  const Mesh* mesh;
  Eigen::Isometry3d T_camera_object;
  uint16_t id;  // written to the id image (0 = background)
};

struct RaycastResult {
  ImageU16 ids;      // nearest object's id
  ImageF32 depth;    // nearest depth, 0 = none
  std::vector<ImageF32> object_depth;  // per object amodal depth, 0 = none
};

// Casts through pixels (u, v) of a canvas that extends `margin_x/y` pixels beyond the image on
// each side (the result covers the canvas; pixel (0,0) of the image is (margin_x, margin_y)).
RaycastResult raycast(const Intrinsics& K, const std::vector<RaycastObject>& objects, int margin_x = 0,
                      int margin_y = 0);

// Small closed test meshes (counter-clockwise outward triangles), metres.
using synth::makeBox;
using synth::makeSphere;

}  // namespace vklabel::test
