#pragma once
// The scene point cloud objects are aligned against, in world coordinates: from a surfel map
// (map.ply, written by `vklabel fuse`), from one RGB-D frame back-projected, or from several log
// frames back-projected with a known trajectory and merged (synthetic scenes).
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/types/frame.h"
#include "core/types/trajectory.h"

namespace vklabel::scene {
struct Scene;
}
namespace vklabel::io {
class FrameSource;
}

namespace vklabel::align {

struct SceneCloud {
  std::vector<Eigen::Vector3f> positions;   // world, metres
  std::vector<Eigen::Vector3f> normals;     // unit, facing the cameras that saw the point
  std::vector<Eigen::Vector3f> colors;      // RGB in [0, 1]; empty when the source has none
  std::vector<float> confidences;           // a PLY's 'confidence' (the surfel map's); else empty
  std::vector<float> radii;                 // a PLY's 'radius' (the surfel map's, metres); else empty
  std::vector<Eigen::Vector3d> viewpoints;  // camera centres (world) the cloud was seen from

  size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
};

// A PLY point cloud (io::readPly) with per-vertex normals: `element vertex` with float/double
// x y z nx ny nz, optional red green blue (uchar, or float in [0, 1]), confidence and radius (kept in
// `confidences`, `radii`); other properties and elements are ignored. ascii, binary_little_endian
// and binary_big_endian.
// Vertices whose confidence is below min_confidence are dropped (the property must then exist).
// A PLY with faces (a triangle mesh: `vklabel mesh`'s mesh.ply) is sampled instead, about
// mesh_spacing_m apart, with face normals and interpolated colours (makeModelCloud).
// Errors name the file and what is wrong.
SceneCloud loadPlyCloud(const std::string& path, std::optional<double> min_confidence = std::nullopt,
                        double mesh_spacing_m = 0.003);
// Binary little-endian x y z nx ny nz red green blue (+ float confidence when given, one per point),
// through io::writePly.
void writePlyCloud(const std::string& path, const SceneCloud& cloud, const std::vector<float>* confidence = nullptr);

struct DepthCloudOptions {
  int stride = 1;  // use every stride-th pixel in u and v
  double min_depth_m = 0.1;
  double max_depth_m = 3.0;
  // Normals come from the differences to the next (strided) pixels in u and v, central where both
  // neighbours are on the same surface, one-sided where one is not. A neighbour is on another
  // surface when its depth differs by more than this fraction of the depth; a pixel with no such
  // neighbour in u or in v is a "flying pixel" between foreground and background and is dropped.
  // One-sided differences keep silhouettes and thin parts (a mug handle is 3 pixels at 320x240).
  double edge_fraction = 0.02;
  // Surface seen more obliquely than this is dropped: there the sensor's lateral error turns into
  // a large depth error.
  double max_incidence_deg = 70.0;
};

// Back-projects a frame (docs/conventions.md: pixel centres at integers) into world coordinates.
// Normals are from the depth image, facing the camera; colour when the frame has it.
SceneCloud cloudFromDepth(const Frame& frame, const Eigen::Isometry3d& T_world_camera,
                          const DepthCloudOptions& options = {});

// Averages the points of each voxel (positions, colours; normals summed and renormalised), so
// merged views of one surface become one point per voxel, in voxel-key order. Viewpoints are kept;
// confidences and radii are not (this and mergeClouds make clouds of back-projected frames, which
// have none).
SceneCloud voxelDownsample(const SceneCloud& cloud, double voxel_m);

// Concatenates clouds (viewpoints too); all must agree on having colours.
SceneCloud mergeClouds(const std::vector<SceneCloud>& clouds);

// How `vklabel align` gets a scene's cloud.
struct SceneCloudOptions {
  // Explicit PLY (points, or a mesh); "mesh" = the scene's mesh (scene.yaml 'mesh'); empty = the
  // scene's map.ply when it exists, else its mesh when it has one.
  std::string cloud_path;
  std::optional<double> min_confidence;  // for PLY clouds with a confidence property
  std::optional<int> frame;              // back-project this one log frame instead of the map
  int frames = 16;                       // log frames merged (evenly spaced) when there is no map
  double voxel_m = 0.003;                // downsampling of merged frames; sample spacing of a mesh
  DepthCloudOptions depth;
};

// The scene side of alignment, prepared once per scene: the points objects may own (those above
// the table when the table frame is known, so the support plane does not drag models into it),
// every point (what the cameras saw, for visibility reasoning), the camera centres, the table frame.
struct AlignTarget {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> colors;  // of `points`; empty when the cloud has none
  std::vector<Eigen::Vector3f> all_points;
  std::vector<Eigen::Vector3d> viewpoints;
  std::optional<Eigen::Isometry3d> T_world_table;
};

// table_clearance_m: points lower than this above the table are not object points (sensor noise
// on the table top is a few mm).
AlignTarget makeTarget(const SceneCloud& cloud, const std::optional<Eigen::Isometry3d>& T_world_table,
                       double table_clearance_m = 0.005);

// T_world_camera of log frame i: by index when the trajectory has one pose per frame, else the
// pose nearest in time (within 20 ms). `what` (the trajectory's path) names it in errors.
Eigen::Isometry3d poseOfFrame(const Trajectory& trajectory, const io::FrameSource& log, size_t i,
                              const std::string& what);

// T_world_camera of at most max_count views evenly spread over the scene's trajectory; the
// identity (frame 0 is the world frame) when the scene has no trajectory yet.
std::vector<Eigen::Isometry3d> sceneCameraPoses(const scene::Scene& scene, size_t max_count = 64);

// The surfel map written by `vklabel fuse`, relative to the scene folder.
inline constexpr const char* kMapFile = "map.ply";

// The scene's cloud: `cloud_path`, else map.ply, else the scene's mesh, else log frames
// back-projected with the scene's trajectory. Viewpoints come from the trajectory when the scene has one (a single frame without a
// trajectory is the world origin, docs/conventions.md). `source` (optional) receives a one-line
// description for messages.
SceneCloud loadSceneCloud(const scene::Scene& scene, const SceneCloudOptions& options, std::string* source = nullptr);

}  // namespace vklabel::align
