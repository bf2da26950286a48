// `vklabel synth`: renders the layout and writes the log, the scene folder and ground truth.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "core/io/camera_file.h"
#include "core/io/files.h"
#include "core/io/image_io.h"
#include "core/io/trajectory_io.h"
#include "core/mesh/object_library.h"
#include "core/render/label_renderer.h"
#include "core/render/shaded_renderer.h"
#include "core/scene/scene.h"
#include "core/synth/synth.h"
#include "core/types/error.h"
#include "core/util/thread_pool.h"

namespace vklabel::synth {

namespace fs = std::filesystem;

namespace {

constexpr double kTumDepthScale = 5000.0;  // TUM RGB-D: depth PNG value / 5000 = metres

ImageU16 toDepthPng(const ImageF32& depth) {
  ImageU16 out(depth.width, depth.height, 0);
  for (size_t i = 0; i < depth.data.size(); ++i)
    out.data[i] = uint16_t(std::clamp(std::lround(double(depth.data[i]) * kTumDepthScale), 0l, 65535l));
  return out;
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(a.linear()).slerp(t, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  T.translation() = (1 - t) * a.translation() + t * b.translation();
  return T;
}

void writeText(const std::string& path, const std::string& text) { io::writeFileAtomic(path, text.data(), text.size()); }

}  // namespace

void generate(const gpu::Context& ctx, const SynthConfig& c, const std::string& out_dir,
              const std::function<void(int, int)>& progress) {
  VKL_CHECK(!c.models_dir.empty()) << "synth: no models folder given";
  const mesh::ObjectLibrary library = mesh::ObjectLibrary::fromFolder(c.models_dir);
  std::vector<std::string> names = c.objects;
  if (names.empty()) {
    VKL_CHECK(c.num_objects >= 1 && size_t(c.num_objects) <= library.size())
        << "synth: --num-objects " << c.num_objects << " but the library has " << library.size() << " objects";
    std::vector<std::string> all;
    for (const auto& o : library.objects()) all.push_back(o.name);
    std::mt19937 rng(c.seed + 101u);
    std::shuffle(all.begin(), all.end(), rng);
    names.assign(all.begin(), all.begin() + c.num_objects);
  }
  mesh::MeshCache cache;
  std::vector<std::shared_ptr<const Mesh>> meshes;
  std::vector<const Mesh*> mesh_ptrs;
  for (const auto& n : names) {
    std::vector<std::string> warnings;
    meshes.push_back(cache.get(library.get(n), &warnings));
    for (const auto& w : warnings) std::fprintf(stderr, "vklabel synth: warning: %s\n", w.c_str());
    mesh_ptrs.push_back(meshes.back().get());
  }
  SynthLayout layout = makeLayout(c, mesh_ptrs);
  std::vector<const ObjectClass*> classes;
  for (const auto& n : names) classes.push_back(&library.get(n));
  assignClasses(layout, classes);

  // Build in a sibling folder and rename at the end: an interrupted run leaves no half scene.
  const fs::path final_dir = fs::absolute(out_dir).lexically_normal();
  VKL_CHECK(!fs::exists(final_dir) || fs::is_empty(final_dir))
      << out_dir << ": exists and is not empty; choose a new folder";
  const fs::path dir = final_dir.string() + ".partial";
  fs::remove_all(dir);
  try {
    fs::create_directories(dir / "log" / "rgb");
    fs::create_directories(dir / "log" / "depth");
    fs::create_directories(dir / "gt");
    const Intrinsics& K = c.intrinsics;

    render::ShadedRenderer shaded(ctx, K);
    std::vector<render::ShadedItem> items;
    const Mesh table = makeTexturedBox({float(layout.table_size.x()), float(layout.table_size.y()), 0.04f},
                                       woodTexture(256, c.seed), 0.5f, false);
    const Mesh room = makeTexturedBox({6.0f, 6.0f, 3.0f}, tileTexture(256, c.seed + 5), 0.6f, true);
    Eigen::Isometry3d T_table = Eigen::Isometry3d::Identity(), T_room = Eigen::Isometry3d::Identity();
    T_table.translation() << 0, 0, -0.02;  // top face at z = 0
    T_room.translation() << 0, 0, 1.5 - 0.78;  // floor 0.78 m below the table top
    items.push_back({shaded.addMesh(table), T_table, 0});
    items.push_back({shaded.addMesh(room), T_room, 0});
    render::LabelRenderer labeller(ctx, {.intrinsics = K});
    std::vector<render::RenderItem> label_items;
    for (size_t i = 0; i < layout.objects.size(); ++i) {
      const auto& o = layout.objects[i];
      items.push_back({shaded.addMesh(*mesh_ptrs[i]), o.T_world_object, uint16_t(o.instance_id)});
      label_items.push_back({labeller.addMesh(*mesh_ptrs[i]), o.T_world_object, uint16_t(o.class_id),
                             uint16_t(o.instance_id)});
    }

    std::string rgb_txt = "# color images\n# file: vklabel synth\n# timestamp filename\n";
    std::string depth_txt = "# depth maps\n# file: vklabel synth\n# timestamp filename\n";
    // Depth noise and PNG encoding of a frame on every core, as many frames waiting.
    const unsigned threads = std::max(2u, std::thread::hardware_concurrency());
    util::ThreadPool writes(threads, threads);
    std::mt19937 color_rng(c.seed + 7u);
    for (int i = 0; i < c.frames; ++i) {
      const Eigen::Isometry3d& T_wc = layout.trajectory.poses[size_t(i)].T_world_camera;
      render::ShadedFrame f = shaded.render(T_wc, items);
      if (c.motion_blur_samples > 1 && i > 0) {
        // Average colour over the exposure, which ends at the frame's pose.
        std::vector<uint32_t> acc(f.rgb.data.begin(), f.rgb.data.end());
        const Eigen::Isometry3d& prev = layout.trajectory.poses[size_t(i - 1)].T_world_camera;
        for (int s = 1; s < c.motion_blur_samples; ++s) {
          const double t = 1.0 - c.exposure_frames * double(s) / (c.motion_blur_samples - 1);
          const render::ShadedFrame sub = shaded.render(interpolate(prev, T_wc, t), items);
          for (size_t k = 0; k < acc.size(); ++k) acc[k] += sub.rgb.data[k];
        }
        for (size_t k = 0; k < acc.size(); ++k) f.rgb.data[k] = uint8_t(acc[k] / uint32_t(c.motion_blur_samples));
      }
      if (c.noise.enabled && c.noise.color_sigma > 0) {
        std::normal_distribution<double> g(0.0, c.noise.color_sigma);
        for (auto& px : f.rgb.data) px = uint8_t(std::clamp(double(px) + g(color_rng), 0.0, 255.0));
      }
      // Ground-truth labels: visibility against the exact scene depth, so the table and room
      // occlude objects where they should.
      const LabelFrame labels = labeller.renderOne(T_wc, label_items, &f.depth, false);
      char name[32];
      std::snprintf(name, sizeof(name), "%06d", i);
      const double t = layout.trajectory.poses[size_t(i)].timestamp;
      char line[96];
      std::snprintf(line, sizeof(line), "%.6f rgb/%s.png\n", t, name);
      rgb_txt += line;
      std::snprintf(line, sizeof(line), "%.6f depth/%s.png\n", t, name);
      depth_txt += line;
      // The depth noise is seeded per frame, so it runs on the pool with the encoding; the colour
      // noise above draws from one stream over the frames and stays in order here.
      writes.submit([&K, &c, i, dir, name = std::string(name), rgb = std::move(f.rgb), depth = std::move(f.depth),
                     albedo = std::move(f.albedo), cls = labels.class_ids, inst = labels.instance_ids] {
        const ImageF32 noisy = applyDepthNoise(depth, albedo, K, c.noise, c.seed * 100003u + uint32_t(i));
        io::writePngRgb8((dir / "log" / "rgb" / (name + ".png")).string(), rgb);
        io::writePngU16((dir / "log" / "depth" / (name + ".png")).string(), toDepthPng(noisy));
        io::writePngU16((dir / "gt" / (name + "-depth.png")).string(), toDepthPng(depth));
        io::writePngU16((dir / "gt" / (name + "-class.png")).string(), cls);
        io::writePngU16((dir / "gt" / (name + "-instance.png")).string(), inst);
      });
      if (progress) progress(i + 1, c.frames);
    }
    writes.wait();
    writeText((dir / "log" / "rgb.txt").string(), rgb_txt);
    writeText((dir / "log" / "depth.txt").string(), depth_txt);
    io::writeTumTrajectory((dir / "log" / "groundtruth.txt").string(), layout.trajectory);
    CameraModel cam;
    cam.intrinsics = K;
    cam.depth_units_per_metre = kTumDepthScale;
    cam.fps = c.fps;
    io::writeCameraFile((dir / "log" / "camera.yaml").string(), io::CameraFile::fromModel(cam));

    // Scene folder: ground truth as if fused and aligned perfectly.
    mesh::ObjectLibrary used;
    std::vector<ObjectInstance> placed;
    for (const auto& o : layout.objects) {
      if (!used.find(o.object)) used.add(library.get(o.object));
      ObjectInstance p = o;
      p.fit = FitStats{0.0, 1.0, 1.0, true, "ground truth"};
      placed.push_back(p);
    }
    used.save((dir / "object_data.yaml").string());
    io::writeTumTrajectory((dir / "trajectory.txt").string(), layout.trajectory);
    scene::Scene s;
    s.folder = dir.string();
    s.files.log = "log";
    s.files.library = "object_data.yaml";
    s.T_world_table = layout.T_world_table;
    scene::saveObjects((dir / "objects.yaml").string(), placed);
    scene::saveScene(s);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(dir, ec);
    throw;
  }
  if (fs::exists(final_dir)) fs::remove(final_dir);
  fs::rename(dir, final_dir);
}

}  // namespace vklabel::synth
