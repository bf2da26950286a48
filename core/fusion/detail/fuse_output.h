#pragma once
// What the fuse job checks before its first frame and how it writes the scene after its last
// (fuse_job.h): the scene's files are one generation of the folder (io/generation.h), so a kill,
// a full disk or an error leaves the whole old scene or the whole new one.
#include <string>

#include "core/io/generation.h"
#include "core/types/frame.h"
#include "core/types/surfel_map.h"
#include "core/types/trajectory.h"

namespace vklabel::fusion::detail {

// The folder's scene.yaml, when there is one, parses: a broken one is refused before fusing
// (the job would otherwise fail on it only after minutes of fusion).
void checkSceneFile(const std::string& scene_folder);

// Whether the frame's depth can start a map: a first frame without it would leave the map empty
// and every later frame lost, so the job starts at the first frame that has depth.
bool canStartMap(const Frame& frame);

struct FuseOutputs {
  const Trajectory& trajectory;
  const std::string& fusion_log_csv;
  const SurfelMap& map;
  std::string log;      // recorded in scene.yaml
  std::string library;  // recorded in scene.yaml when not empty
};

// trajectory.txt, fusion_log.csv, map.ply, scene.yaml (an existing one updated: what later
// stages wrote stays) and scene.yaml.bak (the previous scene.yaml) into `generation`, which is
// then committed.
void writeScene(io::Generation& generation, const FuseOutputs& files);

}  // namespace vklabel::fusion::detail
