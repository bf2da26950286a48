#include "core/render/label_job.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <map>
#include <mutex>
#include <optional>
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

}  // namespace

LabelScene loadLabelScene(const LabelJobOptions& o, const LabelJobObserver& observer) {
  LabelScene L;
  const scene::Scene sc = scene::loadScene(o.scene);
  if (!sc.files.camera.empty()) L.log_options.camera_file = sc.path(sc.files.camera);
  L.log = io::openLog(sc.path(sc.files.log), L.log_options);
  if (observer.camera)
    observer.camera(std::string(io::formatName(L.log->format())) + " log, camera: " + L.log->cameraOrigin());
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
  S.times = o.times;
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

namespace {

// The frames to render: the range asked for, or the frames with poses. Every frame of it needs a
// pose; a range the trajectory does not serve is refused naming the frames without one.
std::pair<int, int> frameRange(const LabelJobOptions& o, const LabelScene& L, const LabelJobObserver& observer) {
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

// Frames decoded on the pool. A FrameSource is read by one thread at a time, so each read
// borrows one of several copies of the log (opened as reads overlap, at most one per pool thread).
class LogReaders {
 public:
  explicit LogReaders(const LabelScene& L) : L_(L) {}

  std::shared_ptr<const Frame> read(int index) {
    std::unique_ptr<io::FrameSource> log;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!free_.empty()) {
        log = std::move(free_.back());
        free_.pop_back();
      }
    }
    const exporters::StageTimer timer(L_.scene.times, exporters::ExportTimes::kDecode);
    if (!log) log = io::openLog(L_.log->path(), L_.log_options);
    auto f = std::make_shared<Frame>(log->read(size_t(index)));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      free_.push_back(std::move(log));
    }
    VKL_CHECK(!f->color.empty()) << "frame " << index << " of " << L_.log->path()
                                 << " has no colour image; the exports need RGB";
    return f;
  }

 private:
  const LabelScene& L_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<io::FrameSource>> free_;
};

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
  LabelScene L = loadLabelScene(o, observer);
  const ExportScene& S = L.scene;
  const auto [first, end] = frameRange(o, L, observer);

  auto writers = exporters::makeExporters(S);  // checks each format's limits; still nothing written
  // Before the renderer sizes its targets from the camera: the error names the camera file.
  const VkPhysicalDeviceLimits& limits = ctx.limits();
  VKL_CHECK(uint32_t(S.intrinsics.width) <= limits.maxFramebufferWidth &&
            uint32_t(S.intrinsics.height) <= limits.maxFramebufferHeight)
      << L.log->path() << ": the camera (" << L.log->cameraOrigin() << ") is " << S.intrinsics.width << "x"
      << S.intrinsics.height << ", larger than the device renders (" << limits.maxFramebufferWidth << "x"
      << limits.maxFramebufferHeight << ")";
  LabelRendererConfig config;
  config.intrinsics = S.intrinsics;
  if (o.pixel_centre == PixelCentre::Half) {  // the one place the convention acts (label_job.h)
    config.intrinsics.cx -= 0.5;
    config.intrinsics.cy -= 0.5;
  }
  config.visibility_delta_m = float(o.visibility_delta_m);
  config.batch = std::max(1u, o.batch);
  config.read_depth = false;  // no format writes the rendered depth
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

  try {
    for (const auto& e : writers) e->begin();
  } catch (const fs::filesystem_error& e) {  // a folder that cannot be made (read-only, a path through a file)
    VKL_FAIL() << e.path1().string() << ": cannot create the output folder: " << e.code().message();
  }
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
  LogReaders readers(L);
  util::ThreadPool jobs(o.jobs);  // after the renderer and readers: destroyed first, so no job outlives them
  auto since = [](auto t) { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count(); };
  const auto t_render = std::chrono::steady_clock::now();
  if (observer.start) observer.start({0, int(todo.size()), 0.0});
  // The log is read in chunks of as many frames as the renderer keeps in flight. A chunk's frames
  // decode on the pool while the GPU renders the chunk before and each rendered frame's job
  // unpacks its labels and runs the exporters.
  const size_t chunk = size_t(config.batch) * config.in_flight;
  using Decoded = std::vector<std::future<std::shared_ptr<const Frame>>>;
  auto decode = [&](size_t start) {
    Decoded out;
    for (size_t j = start; j < std::min(start + chunk, todo.size()); ++j) {
      auto promise = std::make_shared<std::promise<std::shared_ptr<const Frame>>>();
      out.push_back(promise->get_future());
      jobs.submit([&readers, promise, i = todo[j]] {
        try {
          promise->set_value(readers.read(i));
        } catch (...) {
          promise->set_exception(std::current_exception());
        }
      });
    }
    return out;
  };
  Decoded next = decode(0);
  for (size_t start = 0; start < todo.size(); start += chunk) {
    Decoded current = std::move(next);
    std::vector<std::shared_ptr<const Frame>> frames;
    std::exception_ptr error;  // the first frame that cannot be read: the frames before it are written
    for (auto& f : current) {
      try {
        frames.push_back(f.get());
      } catch (...) {
        error = std::current_exception();
        break;
      }
    }
    if (!error) next = decode(start + chunk);  // read ahead while this chunk renders
    std::vector<Eigen::Isometry3d> poses;
    std::vector<const ImageF32*> depth;
    for (size_t j = 0; j < frames.size(); ++j) {
      poses.push_back(S.trajectory.poses[size_t(L.pose_of_frame[size_t(todo[start + j])])].T_world_camera);
      depth.push_back(&frames[j]->depth);
    }
    if (!frames.empty())
      renderer.renderStream(poses, items, depth, with_masks, [&](std::shared_ptr<const LabelBatch> batch) {
        const size_t first = batch->first(), n = batch->size();
        queueExports(std::move(batch), [&](uint32_t f) {
          ExportFrame ef;
          ef.index = todo[start + first + f];
          ef.timestamp = L.log->timestamp(size_t(ef.index));
          ef.T_world_camera = poses[first + f];
          ef.frame = frames[first + f];
          return ef;
        }, writers, jobs, o.times);
        if (observer.progress) observer.progress({int(start + first + n), int(todo.size()), since(t_render)});
      });
    summary.gpu_ms += renderer.lastGpuMs();
    if (error) {
      jobs.wait();  // the frames before the bad one are complete (and no job still uses the readers)
      std::rethrow_exception(error);
    }
  }
  jobs.wait();
  for (const auto& e : writers) e->finish();
  summary.rendered = int(todo.size());
  summary.seconds = since(t0);
  return summary;
}

void queueExports(std::shared_ptr<const LabelBatch> batch, const std::function<ExportFrame(uint32_t)>& frame,
                  const std::vector<std::unique_ptr<exporters::Exporter>>& writers, util::ThreadPool& jobs,
                  exporters::ExportTimes* times) {
  bool with_masks = false;
  for (const auto& e : writers) with_masks |= e->needsMasks();
  for (uint32_t f = 0; f < batch->size(); ++f)
    jobs.submit([&writers, &jobs, batch, f, with_masks, times, ef = frame(f)]() mutable {
      std::optional<exporters::StageTimer> timer(std::in_place, times, exporters::ExportTimes::kUnpack);
      ef.labels = std::make_shared<const LabelFrame>(batch->frame(f, false));
      if (with_masks) {  // the packed masks are copied (a few % of the unpacked images' bytes)
        auto masks = std::make_shared<exporters::FrameMasks>();
        masks->width = ef.labels->class_ids.width;
        masks->height = ef.labels->class_ids.height;
        masks->words_per_row = batch->maskWordsPerRow();
        const uint32_t* words = batch->maskWords(f);
        VKL_CHECK(words) << "queueExports: the batch was rendered without masks but a format needs them";
        masks->words.assign(words, words + ef.labels->objects.size() * 2 * masks->words_per_row * size_t(masks->height));
        ef.masks = std::move(masks);
      }
      ef.color_png = std::make_shared<const exporters::ColorPng>(ef.frame);
      batch.reset();  // the renderer may reuse the memory once every frame of the batch is unpacked
      timer.reset();
      for (const auto& e : writers) e->writeFrame(ef, jobs);
    });
}

}  // namespace vklabel::render
