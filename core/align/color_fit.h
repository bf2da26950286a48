#pragma once
// The pose that best explains the colour images round a placed object (region-based, as PWP3D:
// Prisacariu and Reid 2012): each pixel's colour is scored by the object's and the background's
// colour histograms, as object where the posed mesh covers it and as background elsewhere. The
// depth fit (ICP) leaves thin and small objects a fraction of a degree off, which their outline in
// every frame shows; docs/alignment.md has the measurements.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/align/silhouette.h"
#include "core/types/image.h"
#include "core/types/intrinsics.h"

namespace vklabel::align {

// One frame's window round the object, as the fit sees it.
struct ColorView {
  int frame = -1;  // log frame, for messages
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  Intrinsics intrinsics;  // of the whole image (the window's pixels keep their image coordinates)
  PixelBox box;
  std::vector<uint16_t> bins;     // per window pixel: its colour's histogram bin (colorBin)
  std::vector<uint8_t> excluded;  // per window pixel: 1 = counts for neither region (another object)
};

struct ColorFitOptions {
  int bins_per_channel = 16;  // histogram bins per RGB channel
  int iterations = 150;       // Nelder-Mead iterations per round, at most
  // Rounds of the fit; each takes the histograms anew at the pose the last one reached, so
  // colours a wrong starting mask mixed up are sorted out.
  int rounds = 2;
  double step_deg = 0.5;     // the first simplex: steps of rotation about each object axis
  double step_m = 0.0005;    // and of translation along each
  // A round ends when the simplex is this fraction of the first steps on every axis.
  double tolerance = 0.05;
  int threads = 0;           // 0: every core
};

// The histogram bin of an RGB colour with bins_per_channel bins per channel.
uint16_t colorBin(const uint8_t* rgb, int bins_per_channel);

// `image`'s window `box` as bins (ColorView::bins).
std::vector<uint16_t> colorBins(const ImageRgb8& image, const PixelBox& box, int bins_per_channel);

struct ColorFit {
  Eigen::Isometry3d T_world_object = Eigen::Isometry3d::Identity();
  double start_cost = 0.0, end_cost = 0.0;  // mean per counted pixel, under the last round's histograms
  size_t pixels = 0;                        // counted pixels over all views
  int evaluations = 0;
};

// Nelder-Mead over the 6 DoF of the pose (rotation vector and translation in the object frame)
// from T_start. Throws when no view has a counted pixel.
ColorFit fitColor(const SilhouetteMesh& mesh, const std::vector<ColorView>& views,
                    const Eigen::Isometry3d& T_world_object_start, const ColorFitOptions& options = {});

// Two poses' outlines compared where they differ: the object and background histograms are taken
// from the pixels both poses cover and those neither covers, and each pixel only one covers
// scores how much likelier its colour is as the region that pose gives it. A mug's handle on one
// side or the other is a stretch of such pixels in every view; outlines that differ by a pixel
// along their edges give little evidence either way.
struct OutlineContest {
  size_t disputed = 0;    // window pixels over all views covered by one pose only (excluded ones not counted)
  size_t covered = 0;     // covered by either
  double evidence = 0.0;  // mean over the disputed pixels of cost(b) - cost(a), in nats: > 0 favours a
};
OutlineContest contestOutlines(const SilhouetteMesh& mesh, const std::vector<ColorView>& views,
                               const Eigen::Isometry3d& T_world_object_a, const Eigen::Isometry3d& T_world_object_b,
                               const ColorFitOptions& options = {});

}  // namespace vklabel::align
