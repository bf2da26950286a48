#include "core/render/label_job.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/io/files.h"
#include "core/io/frame_source.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/object_library.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::render {

using exporters::ExportClass;
using exporters::ExportFrame;
using exporters::ExportScene;
using exporters::num;

namespace fs = std::filesystem;

namespace {

int parseInt(const std::string& s, const std::string& text) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  VKL_CHECK(!s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size() && v >= 0)
      << "--frames '" << text << "': expected A:B with frame numbers >= 0";
  return v;
}

// FNV-1a: a stable digest (std::hash is not guaranteed stable across builds).
struct Digest {
  uint64_t h = 1469598103934665603ull;
  Digest& operator<<(const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;  // separator, so "ab","c" != "a","bc"
    return *this;
  }
  Digest& operator<<(double v) { return *this << num(v); }
  Digest& operator<<(const Eigen::Isometry3d& T) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) *this << T.matrix()(r, c);
    return *this;
  }
  std::string hex() const {
    char buf[20];
    std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
    return buf;
  }
};

struct LoadedScene {
  ExportScene scene;
  std::unique_ptr<io::FrameSource> log;
  std::string trajectory_path;
  std::vector<int> pose_of_frame;  // index into scene.trajectory per log frame, -1: no pose
  int first_posed = 0, end_posed = 0;  // the frames from the first to the last with a pose
  std::vector<std::shared_ptr<const Mesh>> meshes;  // per object
};

LoadedScene load(const LabelJobOptions& o, const LabelJobObserver& observer) {
  LoadedScene L;
  const scene::Scene sc = scene::loadScene(o.scene);
  io::LogOptions log_options;
  if (!sc.files.camera.empty()) log_options.camera_file = sc.path(sc.files.camera);
  L.log = io::openLog(sc.path(sc.files.log), log_options);
  if (observer.camera) observer.camera(L.log->cameraOrigin());
  if (const std::string w = L.log->cameraWarning(); !w.empty() && observer.warning) observer.warning(w);
  VKL_CHECK(L.log->size() > 0) << L.log->path() << ": the log has no frames";

  const std::string traj_path = sc.path(sc.files.trajectory);
  VKL_CHECK(fs::exists(traj_path)) << traj_path << ": no trajectory (run vklabel fuse first)";
  ExportScene& S = L.scene;
  L.trajectory_path = traj_path;
  const Trajectory traj = io::readTrajectory(traj_path, L.log->camera().fps);
  L.pose_of_frame = io::posesOfFrames(traj, *L.log, traj_path);
  // The frames with a pose, in log order and stamped with the log's times; independent of the
  // range rendered, so exports of several ranges share their per-scene files.
  for (size_t i = 0; i < L.pose_of_frame.size(); ++i) {
    int& k = L.pose_of_frame[i];
    if (k < 0) continue;
    if (S.trajectory.empty()) L.first_posed = int(i);
    L.end_posed = int(i) + 1;
    S.trajectory.poses.push_back({L.log->timestamp(i), traj.poses[size_t(k)].T_world_camera});
    k = int(S.trajectory.size()) - 1;
  }
  S.intrinsics = L.log->camera().intrinsics;

  const std::string objects_path = sc.path(sc.files.objects);
  const auto placed = scene::loadObjects(objects_path);
  VKL_CHECK(!placed.empty()) << objects_path << ": no objects placed (align the objects first)";
  std::optional<mesh::ObjectLibrary> library;
  if (!sc.files.library.empty()) library = mesh::ObjectLibrary::load(sc.path(sc.files.library));

  mesh::MeshCache cache;
  std::map<int, ExportClass> classes;
  for (size_t k = 0; k < placed.size(); ++k) {
    const auto& p = placed[k];
    const std::string where = objects_path + ": object " + std::to_string(k + 1) + " ('" + p.object + "')";
    std::string class_name = p.object;
    const ObjectClass* library_class = nullptr;
    ObjectClass entry{.name = p.object, .mesh_path = p.mesh_path};  // the placed mesh, in the library's units
    if (library) {
      const ObjectClass* c = library->find(p.object);
      if (!c) {
        std::string known;
        for (const auto& e : library->objects()) known += (known.empty() ? "" : ", ") + e.name;
        VKL_FAIL() << where << ": not in the object library " << library->source() << " (known: " << known << ")";
      }
      VKL_CHECK(c->label == p.class_id)
          << where << ": class_id " << p.class_id << " but the object library " << library->source()
          << " labels it " << c->label;
      class_name = c->class_name.empty() ? c->name : c->class_name;
      library_class = c;
      entry.scale = c->scale;
    }
    std::vector<std::string> warnings;
    std::shared_ptr<const Mesh> m;
    try {
      m = cache.get(entry, &warnings);
    } catch (const Error& e) {
      VKL_FAIL() << where << ": mesh cannot be loaded: " << e.what();
    }
    for (const auto& w : warnings)
      if (observer.warning) observer.warning("object '" + p.object + "': " + w);
    L.meshes.push_back(m);
    S.objects.push_back(p);
    auto [it, inserted] = classes.try_emplace(p.class_id);
    if (inserted) {
      it->second = {p.class_id, p.object, class_name, p.mesh_path, m,
                    library_class ? mesh::objectSymmetries(*library_class, *m) : ObjectSymmetries{}};
    } else {
      VKL_CHECK(it->second.name == p.object)
          << where << ": class_id " << p.class_id << " is also used by '" << it->second.name << "'";
    }
  }
  // Categories: the whole library when there is one (so scenes share one category list).
  if (library)
    for (const ObjectClass& c : library->objects())
      classes.try_emplace(c.label, ExportClass{c.label, c.name, c.class_name.empty() ? c.name : c.class_name,
                                               c.mesh_path, nullptr});
  for (auto& [id, c] : classes) S.classes.push_back(c);

  S.out_dir = o.out_dir.empty() ? (fs::path(sc.folder) / "labels").string() : fs::absolute(o.out_dir).string();
  S.formats = o.formats;
  Digest d;
  d << "vklabel render 1" << o.visibility_delta_m << L.log->path() << std::to_string(L.log->size())
    << std::string(o.pixel_centre == PixelCentre::Half ? "half" : "integer");
  const Intrinsics& K = S.intrinsics;
  d << std::to_string(K.width) << std::to_string(K.height) << K.fx << K.fy << K.cx << K.cy;
  for (const auto& ob : S.objects)
    d << ob.object << std::to_string(ob.class_id) << std::to_string(ob.instance_id) << ob.mesh_path << ob.T_world_object;
  for (const auto& p : S.trajectory.poses) d << p.timestamp << p.T_world_camera;
  S.fingerprint = d.hex();
  return L;
}

// The frames to render: the range asked for, or the frames with poses. Every frame of it needs a
// pose; a range the trajectory does not serve is refused naming the frames without one.
std::pair<int, int> frameRange(const LabelJobOptions& o, const LoadedScene& L, const LabelJobObserver& observer) {
  const int nframes = int(L.log->size());
  const int first = o.first_frame < 0 ? L.first_posed : o.first_frame;
  const int end = o.end_frame < 0 ? std::max(first + 1, L.end_posed) : o.end_frame;
  VKL_CHECK(first < end && end <= nframes)
      << "--frames " << first << ":" << end << " is outside the log's " << nframes << " frames";
  const std::string posed = "frames " + std::to_string(L.first_posed) + ":" + std::to_string(L.end_posed);
  std::string missing;  // "A:B" per run of frames without a pose, "A" for one frame
  int runs = 0, count = 0;
  for (int i = first; i < end; ++i) {
    if (L.pose_of_frame[size_t(i)] >= 0) continue;
    int j = i;
    while (j + 1 < end && L.pose_of_frame[size_t(j) + 1] < 0) ++j;
    count += j - i + 1;
    if (++runs <= 3) missing += (missing.empty() ? "" : ", ") + (j > i ? std::to_string(i) + ":" + std::to_string(j + 1)
                                                                      : std::to_string(i));
    else if (runs == 4) missing += ", ...";
    i = j;
  }
  const bool asked = o.first_frame >= 0 || o.end_frame >= 0;
  VKL_CHECK(missing.empty()) << (asked ? "--frames " + std::to_string(first) + ":" + std::to_string(end)
                                       : "rendering " + posed)
                             << (count > 1 ? ": frames " : ": frame ") << missing
                             << (count > 1 ? " have no pose in " : " has no pose in ") << L.trajectory_path << " (its "
                             << L.scene.trajectory.size() << " poses are for " << posed << " of the log's "
                             << nframes << "); choose --frames within " << posed << ", or fuse those frames";
  if (!asked && (first > 0 || end < nframes) && observer.warning)
    observer.warning(L.trajectory_path + " has poses for " + posed + " of the log's " + std::to_string(nframes) +
                     ": rendering those");
  return {first, end};
}

}  // namespace

void parseFrameRange(const std::string& text, int* first_frame, int* end_frame) {
  const size_t colon = text.find(':');
  if (colon == std::string::npos) {
    *first_frame = parseInt(text, text);
    *end_frame = *first_frame + 1;
    return;
  }
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  *first_frame = a.empty() ? 0 : parseInt(a, text);
  *end_frame = b.empty() ? -1 : parseInt(b, text);
  VKL_CHECK(*end_frame < 0 || *end_frame > *first_frame) << "--frames '" << text << "': empty range";
}

LabelJobResult runLabelJob(const gpu::Context& ctx, const LabelJobOptions& o, const LabelJobObserver& observer) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedScene L = load(o, observer);
  const ExportScene& S = L.scene;
  const auto [first, end] = frameRange(o, L, observer);

  auto writers = exporters::makeExporters(S);  // checks each format's limits; still nothing written
  LabelRendererConfig config;
  config.intrinsics = S.intrinsics;
  if (o.pixel_centre == PixelCentre::Half) {  // the one place the convention acts (label_job.h)
    config.intrinsics.cx -= 0.5;
    config.intrinsics.cy -= 0.5;
  }
  config.visibility_delta_m = float(o.visibility_delta_m);
  config.batch = std::max(1u, o.batch);
  LabelRenderer renderer(ctx, config);
  std::map<const Mesh*, uint32_t> mesh_ids;
  std::vector<RenderItem> items;
  for (size_t k = 0; k < S.objects.size(); ++k) {
    const Mesh* m = L.meshes[k].get();
    if (!mesh_ids.count(m)) mesh_ids[m] = renderer.addMesh(*m);
    items.push_back({mesh_ids[m], S.objects[k].T_world_object, uint16_t(S.objects[k].class_id),
                     uint16_t(S.objects[k].instance_id)});
  }
  bool with_masks = false;
  for (const auto& e : writers) with_masks |= e->needsMasks();

  for (const auto& e : writers) e->begin();
  std::vector<int> todo;
  // A frame counts as done when every file of it decodes (io::fileIsComplete): a file cut short
  // (a disk that filled, a copy interrupted) is rendered again, not trusted for its name. The
  // files are read in parallel: a resumed render reads every file it keeps.
  {
    std::vector<char> complete(size_t(end - first), 1);
    util::ThreadPool check(o.jobs);
    for (int i = first; i < end; ++i)
      check.submit([&, i] {
        for (const auto& e : writers)
          for (const auto& f : e->frameFiles(i))
            if (!io::fileIsComplete(f)) {
              complete[size_t(i - first)] = 0;
              return;
            }
      });
    check.wait();
    for (int i = first; i < end; ++i)
      if (!complete[size_t(i - first)]) todo.push_back(i);
  }

  LabelJobResult summary;
  summary.out_dir = S.out_dir;
  summary.device = ctx.info().name;
  summary.frames_in_range = end - first;
  summary.skipped = summary.frames_in_range - int(todo.size());
  util::ThreadPool jobs(o.jobs);  // after the renderer: destroyed first, so no job outlives its batch
  auto since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  const auto t_render = std::chrono::steady_clock::now();
  if (observer.start) observer.start({0, int(todo.size()), 0.0});
  // The log is read in chunks of as many frames as the renderer keeps in flight; within a chunk
  // the GPU renders ahead while each frame's job unpacks its labels and runs the exporters.
  const size_t chunk = size_t(config.batch) * config.in_flight;
  for (size_t start = 0; start < todo.size(); start += chunk) {
    const size_t count = std::min(chunk, todo.size() - start);
    std::vector<std::shared_ptr<const Frame>> frames;
    std::vector<Eigen::Isometry3d> poses;
    std::vector<const ImageF32*> depth;
    for (size_t j = 0; j < count; ++j) {
      const int i = todo[start + j];
      auto f = std::make_shared<Frame>(L.log->read(size_t(i)));
      VKL_CHECK(!f->color.empty()) << "frame " << i << " of " << L.log->path()
                                   << " has no colour image; the exports need RGB";
      frames.push_back(f);
      poses.push_back(S.trajectory.poses[size_t(L.pose_of_frame[size_t(i)])].T_world_camera);
      depth.push_back(&f->depth);
    }
    renderer.renderStream(poses, items, depth, with_masks, [&](std::shared_ptr<const LabelBatch> batch) {
      const size_t first = batch->first(), n = batch->size();
      queueExports(std::move(batch), [&](uint32_t f) {
        ExportFrame ef;
        ef.index = todo[start + first + f];
        ef.timestamp = L.log->timestamp(size_t(ef.index));
        ef.T_world_camera = poses[first + f];
        ef.frame = frames[first + f];
        return ef;
      }, writers, jobs);
      if (observer.progress) observer.progress({int(start + first + n), int(todo.size()), since(t_render)});
    });
    summary.gpu_ms += renderer.lastGpuMs();
  }
  jobs.wait();
  for (const auto& e : writers) e->finish();
  summary.rendered = int(todo.size());
  summary.seconds = since(t0);
  return summary;
}

void queueExports(std::shared_ptr<const LabelBatch> batch, const std::function<ExportFrame(uint32_t)>& frame,
                  const std::vector<std::unique_ptr<exporters::Exporter>>& writers, util::ThreadPool& jobs) {
  for (uint32_t f = 0; f < batch->size(); ++f)
    jobs.submit([&writers, &jobs, batch, f, ef = frame(f)]() mutable {
      ef.labels = std::make_shared<const LabelFrame>(batch->frame(f));
      ef.color_png = std::make_shared<const exporters::ColorPng>(ef.frame);
      batch.reset();  // the renderer may reuse the memory once every frame of the batch is unpacked
      for (const auto& e : writers) e->writeFrame(ef, jobs);
    });
}

}  // namespace vklabel::render
