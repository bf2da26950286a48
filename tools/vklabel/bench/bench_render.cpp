// vklabel bench render: labelled frames per second of the label rasteriser on an in-memory
// YCB scene (synth::makeLayout): render only in the full BOP mode for several batch sizes (wall
// clock and per-stage GPU timestamps) and in the labels + depth mode; with --pyrender, pyrender on
// the same poses in the same run (tools/bench_pyrender.py); then written, labels + depth and the
// full export. docs/benchmarks.md defines each row. --export-poses writes the scene for running
// tools/bench_pyrender.py by hand.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <thread>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/export/exporter.h"
#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/mesh/object_library.h"
#include "core/render/label_job.h"
#include "core/render/label_renderer.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "tools/vklabel/bench/bench.h"
#include "tools/vklabel/gpu_options.h"
#include "tools/vklabel/bench/peer.h"

namespace vklabel::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RenderBenchOptions {
  int width = 640;
  int height = 480;
  int frames = 300;
  int objects = 6;
  std::string models = "../shared/data/ycb-models";
  std::vector<unsigned> batches = {1, 8, 16, 32, 64};
  unsigned write_batch = 0;  // 0: the fastest of `batches` in each mode
  unsigned in_flight = 3;
  unsigned jobs = 0;
  std::string export_poses;
  // The full export's colour image (every frame the same, resampled to the bench's size): a camera
  // photo, since PNG time depends on content.
  std::string color = "../shared/data/7scenes-redkitchen-seq01/frame-000000.color.jpg";
  std::string pyrender_python;  // empty: no peer
  std::string pyrender_script = "tools/bench_pyrender.py";
  uint32_t seed = 1;
};

double seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// CPU time of the calling thread (not wall time: it excludes time the thread waited for a core).
int64_t threadCpuNs() {
  timespec t{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return int64_t(t.tv_sec) * 1000000000 + t.tv_nsec;
}

std::vector<double> rowMajor16(const Eigen::Isometry3d& T) {
  std::vector<double> v;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.push_back(T.matrix()(r, c));
  return v;
}

// Intrinsics, meshes, object poses (T_world_object) and camera poses (T_world_camera), 4x4
// row-major, metres, as JSON for tools/bench_pyrender.py.
void exportPoses(const std::string& path, const Intrinsics& K, const synth::SynthLayout& layout) {
  nlohmann::json j = {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}};
  for (const auto& o : layout.objects)
    j["objects"].push_back({{"mesh", o.mesh_path},
                            {"class_id", o.class_id},
                            {"instance_id", o.instance_id},
                            {"T_world_object", rowMajor16(o.T_world_object)}});
  for (const auto& p : layout.trajectory.poses) j["T_world_camera"].push_back(rowMajor16(p.T_world_camera));
  const std::string text = j.dump(1) + "\n";
  io::writeFileAtomic(path, text.data(), text.size());
}

void benchRender(const GlobalOptions& global, const RenderBenchOptions& o) {
  gpu::Context ctx(contextOptions(global));
  const Intrinsics K = benchIntrinsics(o.width, o.height);

  // The same object choice as `vklabel synth --num-objects N --seed S`.
  const mesh::ObjectLibrary library = mesh::ObjectLibrary::fromFolder(o.models);
  VKL_CHECK(o.objects >= 1 && size_t(o.objects) <= library.size())
      << "--objects " << o.objects << " but " << o.models << " has " << library.size() << " objects";
  std::vector<std::string> names;
  for (const auto& c : library.objects()) names.push_back(c.name);
  std::mt19937 rng(o.seed + 101u);
  std::shuffle(names.begin(), names.end(), rng);
  names.resize(size_t(o.objects));
  mesh::MeshCache cache;
  std::vector<std::shared_ptr<const Mesh>> meshes;
  std::vector<const Mesh*> mesh_ptrs;
  size_t triangles = 0;
  for (const auto& n : names) {
    meshes.push_back(cache.get(library.get(n)));
    mesh_ptrs.push_back(meshes.back().get());
    triangles += meshes.back()->triangles.size();
  }
  synth::SynthConfig cfg;
  cfg.frames = o.frames;
  cfg.intrinsics = K;
  cfg.seed = o.seed;
  synth::SynthLayout layout = synth::makeLayout(cfg, mesh_ptrs);
  std::vector<const ObjectClass*> classes;
  for (const auto& n : names) classes.push_back(&library.get(n));
  synth::assignClasses(layout, classes);
  if (!o.export_poses.empty()) exportPoses(o.export_poses, K, layout);
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& p : layout.trajectory.poses) poses.push_back(p.T_world_camera);

  // full: the BOP mode (render::LabelMode::Full, enlarged canvas); else labels + depth only.
  auto makeRenderer = [&](uint32_t batch, bool full, std::vector<render::RenderItem>& items,
                          render::LabelRaster raster = render::LabelRaster::Auto) {
    auto r = std::make_unique<render::LabelRenderer>(
        ctx, render::LabelRendererConfig{.intrinsics = K,
                                         .enlarged_canvas = full,
                                         .batch = batch,
                                         .in_flight = o.in_flight,
                                         .mode = full ? render::LabelMode::Full : render::LabelMode::LabelsDepth,
                                         .raster = raster,
                                         .read_depth = !full});  // as `vklabel render`: no format writes it
    items.clear();
    for (size_t k = 0; k < layout.objects.size(); ++k)
      items.push_back({r->addMesh(*mesh_ptrs[k]), layout.objects[k].T_world_object,
                       uint16_t(layout.objects[k].class_id), uint16_t(layout.objects[k].instance_id)});
    return r;
  };
  auto slice = [&](size_t first, size_t n) {
    return std::vector<Eigen::Isometry3d>(poses.begin() + long(first), poses.begin() + long(first + n));
  };

  std::printf("device: %s (%s)\n", ctx.info().name.c_str(), ctx.info().driver.c_str());
  std::printf("scene: %d YCB objects (%zu triangles), %d frames at %dx%d, visibility against sensor depth\n",
              o.objects, triangles, o.frames, o.width, o.height);
  // Sensor depth: the scene's exact depth (an untimed pass), so visibility is tested as on a real log.
  std::vector<ImageF32> sensor;
  {
    std::vector<render::RenderItem> items;
    auto r = makeRenderer(8, false, items);
    for (size_t first = 0; first < poses.size(); first += 8)
      for (auto& f : r->render(slice(first, std::min<size_t>(8, poses.size() - first)), items, {}, false))
        sensor.push_back(std::move(f.depth));
  }
  auto sensorSlice = [&](size_t first, size_t n) {
    std::vector<const ImageF32*> d;
    for (size_t i = first; i < first + n; ++i) d.push_back(&sensor[i]);
    return d;
  };

  // Frames/s (wall clock) and GPU ms/frame (timestamps) of rendering every frame once. Full: the
  // BOP mode (labels, depth, per-object amodal and visible masks, BOP statistics on the enlarged
  // canvas), each frame's labels unpacked and its packed masks copied on the pool as `vklabel
  // render` does (render::queueExports), then dropped. Otherwise what pyrender produces: labels and depth of the nearest object, in host
  // memory (renderStream's batches, read in place). The median of `passes` runs over all poses.
  auto measure = [&](uint32_t batch, bool full, int passes, render::LabelRaster raster = render::LabelRaster::Auto) {
    std::vector<render::RenderItem> items;
    auto r = makeRenderer(batch, full, items, raster);
    util::ThreadPool unpack(o.jobs);  // after the renderer: no job outlives its batch
    const size_t warm = std::min<size_t>(batch, poses.size());
    r->render(slice(0, warm), items, sensorSlice(0, warm), full);  // pipeline compilation, buffer allocation
    struct Run {
      double fps = 0.0;
      std::array<double, render::LabelRenderer::kStages> gpu{};  // ms/frame by stage
      render::LabelRenderer::StreamTimes stream;                 // ms/frame
    };
    std::vector<Run> runs;
    for (int pass = 0; pass < passes; ++pass) {
      const auto t0 = Clock::now();
      r->renderStream(poses, items, full ? sensorSlice(0, poses.size()) : std::vector<const ImageF32*>{}, full,
                      [&](std::shared_ptr<const render::LabelBatch> b) {
                        const size_t mask_words = items.size() * 2 * b->maskWordsPerRow() * size_t(K.height);
                        for (uint32_t f = 0; full && f < b->size(); ++f)
                          unpack.submit([b, f, mask_words] {
                            b->frame(f, false);
                            const std::vector<uint32_t> masks(b->maskWords(f), b->maskWords(f) + mask_words);
                          });
                      });
      unpack.wait();
      Run run{double(poses.size()) / seconds(t0), r->lastGpuStagesMs(), r->lastStreamTimes()};
      const double n = double(poses.size());
      for (double& x : run.gpu) x /= n;
      auto& st = run.stream;
      for (double* x : {&st.record_ms, &st.gpu_wait_ms, &st.slot_wait_ms, &st.consume_ms}) *x /= n;
      runs.push_back(run);
    }
    std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.fps < b.fps; });
    return runs[runs.size() / 2];
  };
  auto total = [](const auto& stages) {
    double ms = 0.0;
    for (double x : stages) ms += x;
    return ms;
  };
  std::printf("load average before: %s\n", loadAverage().c_str());
  std::printf("render only, full BOP mode (labels, depth, per-object amodal+visible masks, BOP stats on the "
              "enlarged canvas; %u batches in flight):\n",
              o.in_flight);
  uint32_t best_batch = 1;
  double best_fps = 0.0;
  using R = render::LabelRenderer;
  for (unsigned batch : o.batches) {
    const auto [fps, gpu, stream] = measure(batch, true, 1);
    std::printf("  batch %3u: %8.1f frames/s   GPU %7.3f ms/frame (upload %.3f, clear %.3f, draw %.3f, finish %.3f, "
                "canvas %.3f, readback %.3f)\n",
                batch, fps, total(gpu), gpu[R::kUpload], gpu[R::kClear], gpu[R::kDraw], gpu[R::kFinish],
                gpu[R::kCanvas], gpu[R::kReadback]);
    std::printf("             render thread, ms/frame: record + submit %.3f, wait for GPU %.3f, wait for a free "
                "slot %.3f, hand out %.3f\n",
                stream.record_ms, stream.gpu_wait_ms, stream.slot_wait_ms, stream.consume_ms);
    if (fps > best_fps) best_fps = fps, best_batch = batch;
  }
  const uint32_t write_batch = o.write_batch ? o.write_batch : best_batch;
  // Fast enough on every device for five passes: the median steadies the peer's ratio.
  // On CPU devices the default is the compute rasteriser; the graphics pipeline's row beside it.
  const bool cpu = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  std::printf("render only, labels + depth (what pyrender produces, in host memory; %s rasteriser; median of 5 "
              "passes):\n",
              cpu ? "compute" : "graphics");
  uint32_t ld_batch = 1;
  double fps_ld = 0.0;
  for (unsigned batch : o.batches) {
    const auto [fps, gpu, stream] = measure(batch, false, 5);
    std::printf("  batch %3u: %8.1f frames/s   GPU %7.3f ms/frame\n", batch, fps, total(gpu));
    if (fps > fps_ld) fps_ld = fps, ld_batch = batch;
  }
  if (o.write_batch) ld_batch = o.write_batch;
  if (cpu) {
    const auto [fps_g, gpu_g, stream_g] = measure(ld_batch, false, 5, render::LabelRaster::Graphics);
    std::printf("  graphics pipeline instead (LabelRaster::Graphics): %8.1f frames/s   GPU %7.3f ms/frame\n", fps_g,
                total(gpu_g));
  }

  if (!o.pyrender_python.empty()) {
    // The peer on the same poses, in this run, so both see the same machine load.
    const fs::path json = fs::temp_directory_path() / ("vklabel-bench-poses-" + std::to_string(::getpid()) + ".json");
    exportPoses(json.string(), K, layout);
    double peer_fps = 0.0;
    try {
      peer_fps = runPeer("pyrender", o.pyrender_python + " " + o.pyrender_script + " " + json.string(),
                         "label + depth: %lf frames/s");
    } catch (...) {
      fs::remove(json);
      throw;
    }
    fs::remove(json);
    VKL_CHECK(peer_fps > 0.0) << "pyrender peer reported " << peer_fps << " frames/s";
    std::printf("load average after the peer: %s\n", loadAverage().c_str());
    std::printf("ratio to pyrender: labels + depth %.2fx, full BOP mode %.2fx\n", fps_ld / peer_fps,
                best_fps / peer_fps);
  }

  // Labelled frames written, labels + depth: per frame the instance label image (16-bit PNG) and
  // the rendered depth (16-bit PNG, millimetres), one job per frame on the pool, read in place
  // from the batch while the GPU renders the next ones. Each stage's CPU time (the thread's CPU
  // clock, so other processes on a shared machine do not inflate it) is summed over the threads:
  // threads / (CPU ms per frame) is the frame rate the pool could sustain on idle cores.
  const fs::path out_dir = fs::temp_directory_path() / ("vklabel-bench-render-" + std::to_string(::getpid()));
  // The renderers of both written rows before the pool: they outlive its jobs' batches.
  std::vector<render::RenderItem> items_ld, items_full;
  auto r_ld = makeRenderer(ld_batch, false, items_ld);
  auto r_full = makeRenderer(write_batch, true, items_full);
  util::ThreadPool jobs(o.jobs);
  double fps_written = 0.0, gpu_written = 0.0;
  render::LabelRenderer::StreamTimes stream{};
  std::atomic<int64_t> labels_ns{0}, depth_ns{0}, write_ns{0};
  try {
    fs::create_directories(out_dir);
    r_ld->render(slice(0, 1), items_ld, {}, false);  // pipeline compilation
    const auto t0 = Clock::now();
    r_ld->renderStream(poses, items_ld, {}, false, [&](std::shared_ptr<const render::LabelBatch> batch) {
      for (uint32_t j = 0; j < batch->size(); ++j)
        jobs.submit([&, batch, j] {
          thread_local std::vector<uint8_t> png;  // reused: no allocation per image
          char name[32];
          std::snprintf(name, sizeof(name), "%06zu", batch->first() + j);
          const std::string base = (out_dir / name).string();
          const render::LabelView v = batch->view(j);
          const size_t w = size_t(v.width);
          const int64_t t_start = threadCpuNs();
          io::encodePngU16(v.width, v.height, io::PngContent::Runs, [&](int y, uint16_t* row) {
            const size_t i0 = size_t(y) * w;
            for (size_t x = 0; x < w; ++x) row[x] = render::LabelView::instanceId(v.id(i0 + x));
          }, png);
          const int64_t t_labels = threadCpuNs();
          io::writeFileAtomic(base + "_labels.png", png.data(), png.size());
          const int64_t t_write1 = threadCpuNs();
          io::encodePngU16(v.width, v.height, io::PngContent::Runs, [&](int y, uint16_t* row) {
            const size_t i0 = size_t(y) * w;
            for (size_t x = 0; x < w; ++x) {
              const float mm = v.depth(i0 + x) * 1000.0f + 0.5f;  // rounded; depth >= 0
              row[x] = mm < 65535.5f ? uint16_t(mm) : 0;  // out of range: no depth
            }
          }, png);
          const int64_t t_depth = threadCpuNs();
          io::writeFileAtomic(base + "_depth.png", png.data(), png.size());
          labels_ns += t_labels - t_start;
          depth_ns += t_depth - t_write1;
          write_ns += t_write1 - t_labels + threadCpuNs() - t_depth;
        });
    });
    jobs.wait();
    fps_written = double(poses.size()) / seconds(t0);
    gpu_written = r_ld->lastGpuMs() / double(poses.size());
    stream = r_ld->lastStreamTimes();
  } catch (...) {
    fs::remove_all(out_dir);
    throw;
  }
  fs::remove_all(out_dir);
  const double n = double(poses.size());
  const double cpu_frame = double(labels_ns + depth_ns + write_ns) * 1e-6 / n;
  std::printf("written, labels + depth (2 PNGs per frame: 16-bit instance labels, 16-bit depth mm; %u threads, "
              "batch %u, %u in flight):\n  %8.1f frames/s   GPU %.3f ms/frame\n",
              jobs.threads(), ld_batch, o.in_flight, fps_written, gpu_written);
  std::printf("  pool, CPU ms/frame (thread CPU time summed over threads): labels PNG %.3f, depth PNG %.3f, file writes %.3f; total %.3f "
              "(%u threads allow %.0f frames/s)\n",
              double(labels_ns) * 1e-6 / n, double(depth_ns) * 1e-6 / n, double(write_ns) * 1e-6 / n, cpu_frame,
              jobs.threads(), cpu_frame > 0 ? jobs.threads() / cpu_frame * 1e3 : 0.0);
  std::printf("  render thread, ms/frame: record + submit %.3f, wait for GPU %.3f, wait for a free slot %.3f, queue "
              "jobs %.3f (blocked while the pool is full)\n",
              stream.record_ms / n, stream.gpu_wait_ms / n, stream.slot_wait_ms / n, stream.consume_ms / n);

  // With PNG writing: the exporters of `vklabel render` (all three formats) on all cores, fed as
  // `vklabel render` feeds them (render::queueExports), so this is `vklabel render` less
  // reading the log.
  exporters::ExportScene scene;
  scene.out_dir = (fs::temp_directory_path() / ("vklabel-bench-render-" + std::to_string(::getpid()))).string();
  scene.intrinsics = K;
  scene.trajectory = layout.trajectory;
  scene.formats = exporters::allFormats();
  scene.fingerprint = "bench";
  for (size_t k = 0; k < layout.objects.size(); ++k) {
    const auto& ob = layout.objects[k];
    scene.objects.push_back(ob);
    scene.classes.push_back({ob.class_id, ob.object, ob.object, ob.mesh_path, meshes[k]});
  }
  std::sort(scene.classes.begin(), scene.classes.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  // One colour photo for every frame, read and resampled (nearest pixel) before the clock starts.
  auto color = std::make_shared<ImageRgb8>(o.width, o.height);
  {
    const ImageRgb8 photo = io::readColorImage(o.color);
    for (int v = 0; v < o.height; ++v)
      for (int u = 0; u < o.width; ++u)
        for (int c = 0; c < 3; ++c)
          color->data[(size_t(v) * size_t(o.width) + size_t(u)) * 3 + size_t(c)] =
              photo.data[(size_t(v * photo.height / o.height) * size_t(photo.width) + size_t(u * photo.width / o.width)) * 3 + size_t(c)];
  }
  exporters::ExportTimes times;
  scene.times = &times;
  double fps = 0.0;
  try {
    auto writers = exporters::makeExporters(scene);
    for (auto& w : writers) w->begin();  // models: not timed
    const auto t0 = Clock::now();
    r_full->renderStream(poses, items_full, sensorSlice(0, poses.size()), true,
                         [&](std::shared_ptr<const render::LabelBatch> batch) {
                           const size_t first = batch->first();
                           render::queueExports(std::move(batch), [&](uint32_t f) {
                             exporters::ExportFrame ef;
                             ef.index = int(first + f);
                             ef.timestamp = layout.trajectory.poses[first + f].timestamp;
                             ef.T_world_camera = poses[first + f];
                             auto frame = std::make_shared<Frame>();
                             frame->depth = sensor[first + f];
                             frame->color = *color;
                             ef.frame = frame;
                             return ef;
                           }, writers, jobs, &times);
                         });
    jobs.wait();
    for (auto& w : writers) w->finish();
    fps = double(poses.size()) / seconds(t0);
  } catch (...) {
    fs::remove_all(scene.out_dir);
    throw;
  }
  fs::remove_all(scene.out_dir);
  std::printf("written, full export (LabelFusion + BOP + COCO exporters, every file of `vklabel render`; %u "
              "threads, batch %u):\n  %8.1f frames/s\n",
              jobs.threads(), write_batch, fps);
  double export_ms = 0.0;
  std::printf("  pool, CPU ms/frame (thread CPU time summed over threads):");
  for (int st = exporters::ExportTimes::kUnpack; st < exporters::ExportTimes::kStages; ++st) {
    const double ms = double(times.ns[size_t(st)]) * 1e-6 / n;
    export_ms += ms;
    std::printf("%s %s %.3f", st == exporters::ExportTimes::kUnpack ? "" : ",",
                exporters::ExportTimes::name(exporters::ExportTimes::Stage(st)), ms);
  }
  std::printf("; total %.3f (%u threads allow %.0f frames/s)\n", export_ms, jobs.threads(),
              export_ms > 0 ? jobs.threads() / export_ms * 1e3 : 0.0);
  std::printf("load average after: %s\n", loadAverage().c_str());
}

}  // namespace

void registerBenchRender(CLI::App& bench, const GlobalOptions& global) {
  auto o = std::make_shared<RenderBenchOptions>();
  CLI::App* c = bench.add_subcommand(
      "render", "Labelled frames per second of the label rasteriser on an in-memory YCB scene: render only (full "
                "BOP mode per batch size, labels + depth mode), the pyrender peer (--pyrender), then written");
  c->add_option("--width", o->width, "Image width")->check(CLI::Range(16, 8192));
  c->add_option("--height", o->height, "Image height")->check(CLI::Range(16, 8192));
  c->add_option("--frames", o->frames, "Frames (camera poses of a hand-held orbit)")->check(CLI::Range(1, 100000));
  c->add_option("--objects", o->objects, "YCB objects placed on the table")->check(CLI::Range(1, 21));
  c->add_option("--models", o->models, "Folder of <object>/textured.obj meshes");
  c->add_option("--batch", o->batches, "Batch sizes to try (frames per GPU submission)")->check(CLI::Range(1, 1024));
  c->add_option("--write-batch", o->write_batch,
                "Batch of the written rows (default: the fastest --batch of each mode, labels + depth and full BOP)")
      ->check(CLI::Range(1, 1024));
  c->add_option("--in-flight", o->in_flight, "Batches in flight, each with its own readback memory")
      ->check(CLI::Range(1, 16));
  c->add_option("--jobs", o->jobs, "PNG encoding threads (default: hardware threads)")->check(CLI::Range(1, 256));
  c->add_option("--export-poses", o->export_poses, "Write the scene as JSON for tools/bench_pyrender.py");
  c->add_option("--color", o->color, "Colour image (JPEG/PNG) every frame of the full export writes");
  c->add_option("--seed", o->seed, "Layout seed (as vklabel synth --seed)");
  c->add_option("--pyrender", o->pyrender_python,
                "Python with pyrender: also runs tools/bench_pyrender.py on the same poses in this run (the peer)");
  c->add_option("--pyrender-script", o->pyrender_script, "Path of bench_pyrender.py");
  c->callback([&global, o] { benchRender(global, *o); });
}

}  // namespace vklabel::cli
