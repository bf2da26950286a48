#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/dataset/detail/scene_labels.h"
#include "core/export/exporter.h"
#include "core/io/trajectory_io.h"
#include "core/scene/scene.h"
#include "core/types/error.h"

namespace vklabel::dataset::detail {

namespace fs = std::filesystem;
using exporters::detail::readJson;

namespace {

std::string firstLine(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

int frameRecords(const fs::path& format_dir) {
  int n = 0;
  if (fs::is_directory(format_dir / ".frames"))
    for (const auto& e : fs::directory_iterator(format_dir / ".frames"))
      if (e.path().extension() == ".json" && e.path().filename().string().find(".tmp-") == std::string::npos) ++n;
  return n;
}

}  // namespace

SceneLabels inspectLabels(const ManifestScene& s) {
  const fs::path labels = fs::path(s.path) / "labels";
  const std::string fix = "; run 'vklabel render " + s.path + "' (or build without --no-render)";
  SceneLabels L;
  L.bop_scene = (labels / "bop" / "train" / "000000").string();
  L.bop_models = (labels / "bop" / "models").string();
  L.coco_file = (labels / "coco" / "instances.json").string();
  L.labelfusion = (labels / "labelfusion").string();
  for (exporters::Format f : exporters::allFormats())
    VKL_CHECK(fs::exists(labels / exporters::formatName(f) / ".frames" / "inputs"))
        << s.where << ": " << (labels / exporters::formatName(f)).string() << " is missing or not written by vklabel render" << fix;
  L.fingerprint = firstLine(labels / "bop" / ".frames" / "inputs");
  for (exporters::Format f : exporters::allFormats())
    VKL_CHECK(firstLine(labels / exporters::formatName(f) / ".frames" / "inputs") == L.fingerprint)
        << s.where << ": " << (labels / exporters::formatName(f)).string()
        << " was rendered from other inputs than labels/bop" << fix;
  const fs::path gt_path = fs::path(L.bop_scene) / "scene_gt.json";
  VKL_CHECK(fs::exists(gt_path)) << s.where << ": " << gt_path.string() << " is missing" << fix;
  const Json gt = readJson(gt_path.string());
  for (const auto& [key, value] : gt.items()) L.im_ids.push_back(std::stoi(key));
  std::sort(L.im_ids.begin(), L.im_ids.end());
  VKL_CHECK(!L.im_ids.empty()) << s.where << ": " << gt_path.string() << " has no images" << fix;
  VKL_CHECK(L.im_ids.back() < kImagesPerScene)
      << s.where << ": im_id " << L.im_ids.back() << " is beyond the " << kImagesPerScene << " images a scene may have";
  // A run killed after some frames but before its per-scene files were rebuilt leaves more frame
  // records than the per-scene files list.
  for (exporters::Format f : {exporters::Format::Bop, exporters::Format::Coco})
    VKL_CHECK(frameRecords(labels / exporters::formatName(f)) == int(L.im_ids.size()))
        << s.where << ": " << (labels / exporters::formatName(f)).string() << " has "
        << frameRecords(labels / exporters::formatName(f)) << " rendered frames but its per-scene files list "
        << L.im_ids.size() << " (an interrupted render)" << fix;
  for (const char* f : {"scene_camera.json", "scene_gt_info.json"})
    VKL_CHECK(fs::exists(fs::path(L.bop_scene) / f)) << s.where << ": " << L.bop_scene << "/" << f << " is missing" << fix;
  for (const char* f : {"posegraph.posegraph", "registration_result.yaml"})
    VKL_CHECK(fs::exists(fs::path(L.labelfusion) / f)) << s.where << ": " << L.labelfusion << "/" << f << " is missing" << fix;
  VKL_CHECK(fs::exists(L.coco_file)) << s.where << ": " << L.coco_file << " is missing" << fix;

  // The files of each frame, as the exporters themselves name them.
  exporters::ExportScene scene;
  scene.out_dir = labels.string();
  scene.formats = exporters::allFormats();
  const scene::Scene sc = scene::loadScene(s.path);
  scene.objects = scene::loadObjects(sc.path(sc.files.objects));
  scene.trajectory = io::readTrajectory(sc.path(sc.files.trajectory));  // LabelFusion's writer wants the poses
  for (const auto& [key, objects] : gt.items())
    VKL_CHECK(objects.size() == scene.objects.size())
        << s.where << ": image " << key << " of " << gt_path.string() << " lists " << objects.size()
        << " objects but " << sc.path(sc.files.objects) << " places " << scene.objects.size() << fix;
  for (const auto& writer : exporters::makeExporters(scene))
    for (int im : L.im_ids)
      for (const std::string& file : writer->frameFiles(im))
        VKL_CHECK(fs::exists(file)) << s.where << ": frame " << im << " is incomplete: " << file << " is missing" << fix;
  return L;
}

void linkTree(const std::string& from, const std::string& to, const std::string& base, std::vector<std::string>* files) {
  for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (name.starts_with(".") || name.find(".tmp-") != std::string::npos) {
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    const fs::path dst = fs::path(to) / fs::relative(it->path(), from);
    fs::create_directories(dst.parent_path());
    std::error_code ec;
    fs::remove(dst, ec);
    fs::create_hard_link(it->path(), dst, ec);
    if (ec) fs::copy_file(it->path(), dst, fs::copy_options::overwrite_existing);  // another file system
    files->push_back(fs::relative(dst, base).string());
  }
}

}  // namespace vklabel::dataset::detail
