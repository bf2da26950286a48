#pragma once
// Keyframe database of randomised ferns (Glocker et al., TVCG 2015), as ElasticFusion uses it
// for global loop closure and relocalisation (Whelan et al. IJRR'16 Sec. 6): each frame is
// reduced to a small RGB-D image (80x60); each fern tests R, G, B and depth at one random pixel
// against random thresholds, giving a 4-bit code. Two frames are dissimilar by the fraction of
// ferns whose codes differ. A frame becomes a keyframe when it is dissimilar enough from every
// stored one. CPU only: at 80x60 encoding and lookup are cheap.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "core/types/frame.h"

namespace vklabel::fusion {

struct FernConfig {
  int ferns = 500;                  // EF: 500
  int width = 80, height = 60;      // EF: 80x60 encoding
  float max_depth_m = 3.0f;         // depth thresholds drawn in [0, max] (EF: the depth cutoff)
  float keyframe_dissimilarity = 0.3095f;  // EF: fernThresh 0.3095: add when above for all
  uint32_t seed = 1;
};

struct FernKeyframe {
  uint32_t time = 0;  // engine frame counter when it was stored
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  std::vector<uint8_t> code;  // one 4-bit code per fern
};

struct FernMatch {
  int keyframe = -1;            // index into keyframes(), -1: none
  float dissimilarity = 1.0f;   // fraction of ferns that differ
};

class FernDatabase {
 public:
  explicit FernDatabase(const FernConfig& config = {});

  // The frame's fern codes (any size; depth in metres, 0 invalid; colour may be empty: grey).
  std::vector<uint8_t> encode(const Frame& frame) const;
  // The most similar stored keyframe created at or before `max_time` (none when empty).
  FernMatch bestMatch(const std::vector<uint8_t>& code, uint32_t max_time) const;
  // Stores the frame when it differs from every keyframe by more than the threshold; returns
  // whether it did.
  bool addIfNovel(const std::vector<uint8_t>& code, const Eigen::Isometry3d& T_world_camera, uint32_t time);

  const std::vector<FernKeyframe>& keyframes() const { return keyframes_; }
  // Loop closure moves the map; the stored poses follow (Deformation applied by the caller).
  std::vector<FernKeyframe>& keyframes() { return keyframes_; }

 private:
  struct Fern {
    int u, v;
    float depth_m;
    uint8_t r, g, b;
  };
  FernConfig config_;
  std::vector<Fern> ferns_;
  // Inverted index: per fern and code value, the keyframes with that code (EF's conservatory).
  std::vector<std::array<std::vector<uint32_t>, 16>> index_;
  std::vector<FernKeyframe> keyframes_;
};

}  // namespace vklabel::fusion
