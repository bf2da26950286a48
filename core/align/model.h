#pragma once
// A mesh prepared for alignment: dense surface samples (mesh::sampleSurface, not the vertices,
// which are sparse on large flat faces) with a KD-tree, in the object frame.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "core/align/point_index.h"
#include "core/types/mesh.h"
#include "core/types/object.h"
#include "core/types/symmetry.h"

namespace vklabel::align {

struct ModelCloud {
  std::string name;
  std::vector<SurfacePoint> samples;  // object frame
  // Surface colour at each sample (RGB in [0, 1]) from the texture or the vertex colours; empty
  // when the mesh has neither.
  std::vector<Eigen::Vector3f> colors;
  // Per sample, when there are colours: the luminance (Rec. 601) and its gradient along the
  // surface (per metre, in the sample's tangent plane), the linear colour model of coloured ICP
  // (Park et al., ICCV 2017) that lets colour edges pin directions the shape leaves free.
  std::vector<float> luminance;
  std::vector<Eigen::Vector3f> luminance_gradients;
  PointIndex index;                                    // over the sample positions
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of the surface (area-weighted)
  double radius = 0.0;                                 // largest distance of a sample from the centroid
  double spacing = 0.0;                                // sampling spacing, metres
  // The library's symmetries (mesh::objectSymmetries), object frame: poses equal up to one of
  // them are one answer to the aligner. Empty from makeModelCloud, set by makeObjectModel.
  ObjectSymmetries symmetries;
};

// Rec. 601 luma of an RGB colour in [0, 1].
float luminance(const Eigen::Vector3f& rgb);

// Default 2 mm: a few 10k points for a YCB object, and point-to-plane residuals against the
// samples' exact triangle normals are then independent of the spacing.
ModelCloud makeModelCloud(const Mesh& mesh, double spacing_m = 0.002, uint32_t seed = 1);
// The same for a library object (mesh loaded by mesh::loadObjectMesh): with its symmetries.
ModelCloud makeObjectModel(const ObjectClass& object, const Mesh& mesh);

// How differently two poses place the model's surface: the distances from each posed sample (every
// `stride`-th) to the nearest point of the surface in the other pose. Their mean is ADD-S
// (Hinterstoisser et al., ACCV 2012), about zero for poses that differ by a symmetry of the shape.
// Their 99th percentile also catches poses that differ only in a small part (a mug turned about its
// axis moves just the handle): a true symmetry keeps it at the scan's noise level.
struct SurfaceDistance {
  double mean_m = 0.0;
  double p99_m = 0.0;
};
SurfaceDistance surfaceDistance(const ModelCloud& model, const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                size_t stride = 16);

// How far apart two poses are as answers: ADD (the mean distance of each posed sample, every
// `stride`-th, to itself in the other pose; Hinterstoisser et al. 2012) minimised over the
// model's declared symmetries, as BOP's MSSD minimises (eval::symmetryTransforms). Unlike
// surfaceDistance it tells a box from its half-turned twin unless the library declares the turn.
double symmetricAdd(const ModelCloud& model, const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                    size_t stride = 32);

}  // namespace vklabel::align
