#pragma once
// The mesh job (`vklabel mesh`, and any caller that needs a surface from a scene folder): the
// scene's log integrated along its trajectory into a sparse TSDF volume over a range of frames,
// then marching cubes. Writes the mesh (binary PLY with vertex colours, or OBJ; world frame,
// metres) and records it in scene.yaml as `mesh`: a mesh in the scene folder and scene.yaml are
// one generation of the folder (io/generation.h), so a kill leaves the old pair or the new one. A caller cropping an object sets
// config.crop and write = false, and takes MeshResult::mesh.
#include <string>

#include "core/gpu/context.h"
#include "core/io/frame_source.h"
#include "core/tsdf/tsdf_config.h"
#include "core/tsdf/volume.h"
#include "core/types/intrinsics.h"
#include "core/types/mesh.h"

namespace vklabel::tsdf {

struct MeshJobOptions {
  std::string scene;     // scene folder with a log and a trajectory
  int first_frame = -1;  // log frames [first_frame, end_frame); -1: the first frame with a pose
  int end_frame = -1;    // -1: after the last frame with a pose
  TsdfConfig config;
  std::string out;      // .ply or .obj; empty: SCENE/mesh.ply
  bool write = true;    // false: only MeshResult::mesh
  bool record = true;   // with write: set scene.yaml's `mesh` to the file
};

struct MeshResult {
  Mesh mesh;             // world frame, metres
  std::string out;       // the file written (absolute), empty when not written
  Intrinsics K;
  int frames = 0;        // integrated
  int unposed = 0;       // frames in the range without a trajectory pose (skipped)
  VolumeCounts counts;   // blocks used and the volume's troubles (pool or hash full, out of range)
  uint32_t capacity = 0;  // blocks in the pool
  size_t device_bytes = 0;  // the volume's device memory
  bool stopped = false;  // the observer asked to stop: the mesh has the frames so far
};

class MeshObserver {
 public:
  virtual ~MeshObserver() = default;
  // The log is open (its camera warning, if any, to show) and the range known.
  virtual void started(const io::FrameSource& log, int first_frame, int end_frame) {
    (void)log, (void)first_frame, (void)end_frame;
  }
  // After each integrated frame, the done-th of total; false stops integrating.
  virtual bool frameDone(int done, int total) = 0;
  virtual void extracting() {}  // integration is over, marching cubes starts
};

// Throws vklabel::Error on bad input (no scene, no trajectory, a range outside the log or with
// no posed frame, a bad config, an unknown output extension) and when the volume overflowed in a
// way that loses surface (hash table full), naming the option that fixes it.
MeshResult meshScene(const gpu::Context& ctx, const MeshJobOptions& options, MeshObserver* observer = nullptr);

}  // namespace vklabel::tsdf
