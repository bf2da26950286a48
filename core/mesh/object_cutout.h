#pragma once
// Cutting one object out of a scene mesh (a TSDF mesh of a table top, `vklabel mesh --object`),
// so a scanned object can go into the object library: crop, remove the table, keep the largest
// connected part, close the bottom at table height, simplify, and put the object frame at the
// bottom centre with z along the table normal. docs/meshing.md ("Scanning your own objects").
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh/simplify.h"
#include "core/types/mesh.h"

namespace vklabel::mesh {

// Where the object is. Either a click on it (world, metres) with a radius: a vertical cylinder in
// the table frame around the click, so a tall object is kept whole; or a box in table coordinates.
struct CutoutCrop {
  std::optional<Eigen::Vector3d> click_world;
  double radius_m = 0.15;
  std::optional<Eigen::AlignedBox3d> box_table;

  std::string describe() const;  // "click 0.1,0.2,0.03 radius 0.15 m" / "box ...", for messages
};

struct CutoutOptions {
  // Surface lower than this above the table is table (its noise and the fillet a TSDF leaves where
  // object and table meet); the object's walls are extended straight down from here to the table.
  double table_clearance_m = 0.005;
  std::optional<SimplifyOptions> simplify = SimplifyOptions{};  // nullopt: keep every triangle
};

struct ObjectCutout {
  Mesh mesh;  // object frame (origin at the bottom centre on the table, z up), metres, vertex colours
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();  // the object in the scanned scene
  size_t cropped_triangles = 0;   // in the crop and above the table, before the largest part was chosen
  size_t dropped_parts = 0;       // connected parts other than the largest (by area)
  size_t dropped_triangles = 0;   // their triangles
  size_t bottom_loops = 0;        // holes closed at table height
  size_t triangles_before_simplify = 0;
  double simplify_error_m = 0.0;
  std::vector<std::string> warnings;  // e.g. no rim at table height: the bottom stays open
};

// scene_mesh: world frame, metres (positions shared between triangles or not: they are welded by
// position first). Colours: the mesh's vertex colours, else its texture sampled at the vertices,
// else the diffuse colour. Throws, naming the crop, when nothing of the mesh is in it above the table.
ObjectCutout cutOutObject(const Mesh& scene_mesh, const Eigen::Isometry3d& T_world_table, const CutoutCrop& crop,
                          const CutoutOptions& options = {});

}  // namespace vklabel::mesh
