#pragma once
// The label job: labels every frame of a scene folder (docs/scene.md) with the label rasteriser
// and writes the chosen dataset formats (docs/export.md). A library call, so `vklabel render`, the
// GUI or a Python binding run the same job: options in, an observer for progress, the result out.
//
// Everything is read and checked before the first file is written: the scene, its log and
// camera, the trajectory (poses matched to log frames by timestamp; it may cover part of the log,
// as `fuse --start/--frames` writes it), the frame range (every frame in it needs a pose), the
// objects, the object library, every mesh, and each format's limits. Bad input throws vklabel::Error naming the item.
// Frames are written atomically and a frame whose files all exist is skipped, so re-running
// after a kill writes exactly the missing frames; per-scene files are rebuilt from per-frame
// records, so a resumed export is byte-identical to an uninterrupted one.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/export/exporter.h"
#include "core/gpu/context.h"
#include "core/io/frame_source.h"
#include "core/render/label_renderer.h"
#include "core/util/thread_pool.h"

namespace vklabel::render {

// Where the camera matrix K puts pixel centres. Integer: pixel (i, j) is centred on u = i, v = j
// (OpenCV, and the convention of vklabel's renderers and fusion). Half: centred on u = i + 0.5,
// v = j + 0.5, as bop_toolkit's OpenGL renderers rasterise (docs/conventions.md); rendering so is
// rendering with integer centres and a principal point moved by (-0.5, -0.5).
enum class PixelCentre { Integer, Half };

struct LabelJobOptions {
  std::string scene;  // scene folder
  std::vector<exporters::Format> formats = exporters::allFormats();
  // Frames [first_frame, end_frame) of the log, 0-based; each needs a pose in the trajectory.
  int first_frame = -1;  // -1: the first frame with a pose
  int end_frame = -1;    // -1: after the last frame with a pose
  double visibility_delta_m = 0.015;  // BOP's delta (bop_toolkit calc_gt_info: 15 mm)
  unsigned jobs = 0;    // decode and PNG encode threads, 0 = one per hardware thread
  std::string out_dir;  // empty = SCENE/labels
  uint32_t batch = 8;   // frames per GPU submission (LabelRendererConfig::batch)
  PixelCentre pixel_centre = PixelCentre::Integer;  // the written cam_K stays the log's either way
  exporters::ExportTimes* times = nullptr;  // when set, collects the CPU time by stage (decode, PNGs, writes)
};

// "A:B" (frames A..B-1), "A:" (A to the last frame with a pose: end_frame -1), ":B" (from 0), or
// "A" (one frame). Throws on anything else.
void parseFrameRange(const std::string& text, int* first_frame, int* end_frame);

struct LabelJobProgress {
  int done = 0;  // frames handed to the writers so far in this run
  int todo = 0;  // frames this run renders (the range less the complete ones)
  double elapsed_s = 0.0;  // since the first frame started (loading and checks excluded)
};

struct LabelJobObserver {
  // e.g. a mesh that does not look like metres, a camera from format defaults (cameraWarning)
  std::function<void(const std::string&)> warning;
  // The log's format and where its camera came from (the scene's camera file, the log's, format
  // defaults), e.g. "7-Scenes log, camera: camera-intrinsics.txt".
  std::function<void(const std::string& origin)> camera;
  // After every check passed, before the first frame (done = 0; todo = frames to render).
  std::function<void(const LabelJobProgress&)> start;
  std::function<void(const LabelJobProgress&)> progress;  // after each batch of frames
};

struct LabelJobResult {
  std::string out_dir;
  std::string device;
  int frames_in_range = 0;
  int rendered = 0;  // written by this run
  int skipped = 0;   // complete from an earlier run
  double seconds = 0.0;  // the whole call, loading included
  double gpu_ms = 0.0;  // summed GPU time of the label rasteriser (0 if no timestamps)
};

// A scene as the label job reads it, after every check: the export scene (intrinsics, the
// trajectory of the posed frames stamped with the log's times, objects, classes), the open log,
// which pose each log frame has, and each object's mesh in metres. The Python package loads
// scenes through it, so it renders what `vklabel render` renders.
struct LabelScene {
  exporters::ExportScene scene;
  std::unique_ptr<io::FrameSource> log;
  io::LogOptions log_options;  // how `log` was opened, for the decoders' own copies
  std::string trajectory_path;
  std::vector<int> pose_of_frame;  // index into scene.trajectory per log frame, -1: no pose
  int first_posed = 0, end_posed = 0;  // the frames from the first to the last with a pose
  std::vector<std::shared_ptr<const Mesh>> meshes;  // per object
};
// Reads options.scene (and options.out_dir, formats, visibility_delta_m, pixel_centre for the
// export fingerprint); throws vklabel::Error naming the file and item that is wrong.
LabelScene loadLabelScene(const LabelJobOptions& options, const LabelJobObserver& observer = {});

LabelJobResult runLabelJob(const gpu::Context& ctx, const LabelJobOptions& options,
                           const LabelJobObserver& observer = {});

// The job's step per rendered batch (LabelRenderer::renderStream), public so the render benchmark
// feeds the writers the same way: one pool job per frame unpacks the frame's labels from the
// batch, lets the batch's memory go, and runs every exporter on it (their writes run on that
// job's thread). frame(f) gives frame f of the batch without labels, masks or colour PNG. The
// masks stay packed (exporters::FrameMasks); `times` (may be null) gets the unpacking's CPU time.
void queueExports(std::shared_ptr<const LabelBatch> batch, const std::function<exporters::ExportFrame(uint32_t)>& frame,
                  const std::vector<std::unique_ptr<exporters::Exporter>>& writers, util::ThreadPool& jobs,
                  exporters::ExportTimes* times = nullptr);

}  // namespace vklabel::render
