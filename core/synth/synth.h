#pragma once
// Synthetic RGB-D scenes with exact ground truth (`vklabel synth`): YCB meshes placed without
// interpenetration on a textured table in a textured room, a smooth camera path around them,
// rendered RGB-D with a Kinect-like depth noise model, written as a normal TUM RGB-D log plus a
// scene folder holding the ground-truth trajectory, object poses and label images.
// Everything is deterministic from the seed.
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/gpu/context.h"
#include "core/types/frame.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"
#include "core/types/object.h"
#include "core/types/trajectory.h"

namespace vklabel::synth {

enum class PathKind { HandHeld, RobotScan };

// Kinect v1-like depth sensor model. Defaults from Nguyen, Izadi & Lovell (3DIMPVT 2012) for the
// axial noise, Khoshelham & Elberink (Sensors 2012) for the disparity quantisation, and
// ICL-NUIM (Handa et al. ICRA 2014) for the lateral jitter.
struct DepthNoiseConfig {
  bool enabled = true;
  double range_min_m = 0.4, range_max_m = 4.5;
  double axial_a = 0.0012, axial_b = 0.0019, axial_z0 = 0.4;  // sigma_z = a + b (z - z0)^2
  // The sensor correlates ~9x9 pixel windows (Khoshelham & Elberink 2012), so its noise is
  // spatially smooth: most of sigma_z comes from a field with this correlation length, the rest
  // is per pixel.
  double noise_correlation_px = 6.0;
  double independent_fraction = 0.3;
  double lateral_sigma_px = 0.5;     // depth sampled at a jittered pixel position
  double focal_baseline_px_m = 43.5;  // f * b (580 px * 0.075 m): disparity = fb / z
  double disparity_step_px = 0.125;   // 1/8 pixel disparity quantisation
  double edge_threshold_m = 0.03;     // depth jump that makes a pixel an edge
  double edge_dropout = 0.6;          // dropout probability on edges
  double random_dropout = 0.005;
  double dark_albedo = 0.12;          // albedo luminance below which depth goes missing
  double dark_dropout = 0.85;
  double grazing_deg = 78.0;          // incidence beyond which (shiny, grazing) depth goes missing
  double color_sigma = 2.0;           // RGB noise, 8-bit levels
};

struct SynthConfig {
  std::string models_dir;            // folder of <object>/textured.obj (ycb-models)
  std::vector<std::string> objects;  // names; empty = a random choice of `num_objects`
  int num_objects = 5;
  int frames = 300;
  double fps = 30.0;
  Intrinsics intrinsics;             // resolution and camera
  PathKind path = PathKind::HandHeld;
  double orbit_radius_m = 0.75;
  double orbit_degrees = 120.0;      // angle swept by the hand-held orbit
  double elevation_deg = 40.0;
  double wobble_m = 0.02;            // hand-held translational wobble amplitude
  DepthNoiseConfig noise;
  int motion_blur_samples = 1;       // > 1: colour averaged over sub-frame renders
  double exposure_frames = 0.5;      // exposure as a fraction of the frame interval
  uint32_t seed = 1;
};

// The generated layout (before rendering): object poses and the camera path.
struct SynthLayout {
  std::vector<ObjectInstance> objects;  // no fit: placed, not aligned
  Trajectory trajectory;           // T_world_camera per frame, t = i / fps
  Eigen::Isometry3d T_world_table;  // table top frame: z up, origin at the top centre
  Eigen::Vector2d table_size;       // metres
};

// Places objects and builds the path (CPU only). Throws when the objects do not fit the table.
SynthLayout makeLayout(const SynthConfig& config, const std::vector<const Mesh*>& meshes);
// Gives placed object k the name, mesh and class id of classes[k] and instance id k + 1.
void assignClasses(SynthLayout& layout, const std::vector<const ObjectClass*>& classes);

// Camera paths, exposed for tests.
Trajectory handHeldPath(const SynthConfig& c, const Eigen::Vector3d& target);
Trajectory robotScanPath(const SynthConfig& c, const Eigen::Vector3d& target);

// Applies the depth sensor model to an exact depth image (metres), deterministic per seed.
ImageF32 applyDepthNoise(const ImageF32& depth, const ImageGray8& albedo, const Intrinsics& K,
                         const DepthNoiseConfig& c, uint32_t seed);

// Generates the scene into `out_dir`: out_dir/log (TUM RGB-D folder with camera.yaml and
// groundtruth.txt), scene.yaml, trajectory.txt, objects.yaml, object_data.yaml,
// gt/NNNNNN-{class,instance}.png (uint16) and gt/NNNNNN-depth.png (the exact depth before the
// sensor model, uint16, 1/5000 m as the log's). `progress(done, total)` is called per frame.
void generate(const gpu::Context& ctx, const SynthConfig& config, const std::string& out_dir,
              const std::function<void(int, int)>& progress = {});

// The sequence loop closure is measured on (tests/fusion/loop/loop_closure_test.cpp,
// `vklabel bench loop`): a textured room (3 x 2.5 x 3 m, y down) with boxes and spheres all
// around its centre, so a camera turning on the spot always sees corners and objects. The
// camera makes a full turn on a 0.25 m circle, looking outwards and 20 degrees down, and ends
// where it started. Poses are T_world_camera with world = the first camera (the fusion
// engine's world).
class LoopRoom {
 public:
  // noise_seed picks another, equally likely draw of the depth noise (the drift differs).
  LoopRoom(const gpu::Context& ctx, const Intrinsics& K, uint32_t noise_seed = 0);
  ~LoopRoom();
  LoopRoom(const LoopRoom&) = delete;
  LoopRoom& operator=(const LoopRoom&) = delete;
  // frames + 1 poses evenly round the turn; the last is the first.
  static std::vector<Eigen::Isometry3d> path(int frames);
  // Rendered RGB-D, timestamp index / 30 s; with the Kinect depth noise model (its pixel
  // quantities scaled to this image width), deterministic per index.
  Frame frame(const Eigen::Isometry3d& T_world_camera, int index, bool noise = true);
  // The geometry in the world frame (for ray casting the true surface).
  struct Object {
    const Mesh* mesh;
    Eigen::Isometry3d T_world_object;
  };
  const std::vector<Object>& objects() const;

 private:
  struct Impl;
  Intrinsics K_;
  uint32_t noise_seed_;
  std::unique_ptr<Impl> impl_;
};

// Procedural content (exposed for tests): table and room meshes with textures; closed boxes
// and spheres (counter-clockwise outward triangles, metres, centred at the origin).
Mesh makeBox(const Eigen::Vector3f& size);
Mesh makeSphere(float radius, int rings = 16, int segments = 32);
Mesh makeTexturedBox(const Eigen::Vector3f& size, const ImageRgb8& texture, float texture_repeat_m, bool inward);
ImageRgb8 woodTexture(int size, uint32_t seed);
ImageRgb8 tileTexture(int size, uint32_t seed);

}  // namespace vklabel::synth
