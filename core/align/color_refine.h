#pragma once
// The last step of an alignment: the depth fit's pose moved to where the object's outline agrees
// with the colour images of the log (fitColor), through the scene's trajectory. The objects placed
// before count for neither region where they cover a window. The move is kept only when it is
// small (the colour fit polishes, it does not search) and the pose still passes the depth fit's
// quality checks; otherwise the depth fit's pose stays, with the reason.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/align/color_fit.h"
#include "core/align/refine.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"

namespace vklabel::align {

struct ColorRefineOptions {
  bool enabled = true;
  size_t max_views = 24;   // log frames used, evenly spread over those that see the object
  size_t candidates = 96;  // frames examined, evenly spaced over the log
  int margin_px = 15;      // window round the object's projection
  // Least share of the object's projected box inside the image for a frame to be a view.
  double min_in_image = 0.5;
  size_t min_views = 3;
  // Largest move kept: the mean distance the model's surface moves (ADD, minimised over the
  // library's symmetries, so a can turning about its axis does not count). Larger moves are not
  // the polish this is for: the pose stays.
  double max_move_m = 0.003;
  size_t max_triangles = 4000;  // of the silhouette mesh
  ColorFitOptions fit;
};

struct ColorRefinement {
  PoseFit pose;         // the pose kept and its quality
  bool moved = false;   // whether it is the colour fit's
  std::string note;     // one line: what the fit did, or why it did not run or was not kept
  size_t views = 0;
  std::optional<ColorFit> color;  // when the fit ran
};

// `depth_fit` (from refinePose on `target`) polished by colour. `object` and `object_mesh` are the
// object being placed; `library` gives the meshes of the objects already placed in the scene.
ColorRefinement refineByColor(const scene::Scene& scene, const mesh::ObjectLibrary& library, const Mesh& object_mesh,
                              const AlignTarget& target, const ModelCloud& model, const PoseFit& depth_fit,
                              const RefineOptions& refine, const ColorRefineOptions& options = {});

// A 1-click that geometry left unsure between different answers (OneClickResult::best and its
// rivals, different up to the library's symmetries): each is polished by colour, and their
// outlines are compared pairwise where they differ (contestOutlines). The answer is the one whose
// colours are likelier than every other's by at least `min_evidence` nats a disputed pixel, over
// at least `min_disputed` pixels, when its pose passes the depth fit's checks. A mug's handle is
// where such answers differ: a few points to the depth fit, a patch of every view.
struct OutlineGate {
  // Nats per disputed pixel: the winner's labelling of them e^2 = 7.4x likelier. An answer set
  // without the true pose still has a best of them, only by less (docs/alignment.md).
  double min_evidence = 2.0;
  size_t min_disputed = 100;  // pixels over all views: below, outlines that differ by their edges
};
struct ColorSettlement {
  bool settled = false;
  size_t winner = 0;       // index into the answers (when settled)
  ColorRefinement answer;  // the winner's polish (when settled)
  std::string note;        // one line: the closest contest and the verdict, or why it could not tell
};
ColorSettlement settleByColor(const scene::Scene& scene, const mesh::ObjectLibrary& library, const Mesh& object_mesh,
                              const AlignTarget& target, const ModelCloud& model, const std::vector<PoseFit>& answers,
                              const RefineOptions& refine, const ColorRefineOptions& options = {},
                              const OutlineGate& gate = {});

}  // namespace vklabel::align
