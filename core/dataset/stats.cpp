#include "core/dataset/stats.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "core/dataset/manifest.h"
#include "core/eval/plot.h"
#include "core/export/label_colors.h"
#include "core/export/output.h"
#include "core/io/image_io.h"
#include "core/types/error.h"

namespace vklabel::dataset {

namespace fs = std::filesystem;
using exporters::detail::Json;
using exporters::detail::padded;
using exporters::detail::readJson;

namespace {

// The scene folders of each split, sorted.
std::vector<std::pair<std::string, std::vector<fs::path>>> bopScenes(const std::string& root) {
  std::vector<std::pair<std::string, std::vector<fs::path>>> out;
  for (const std::string& split : splitNames()) {
    const fs::path dir = fs::path(root) / split;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> scenes;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_directory() && fs::exists(e.path() / "scene_gt.json")) scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    if (!scenes.empty()) out.emplace_back(split, scenes);
  }
  VKL_CHECK(!out.empty()) << root << ": not a BOP dataset (no train/, val/ or test/ scene with scene_gt.json; "
                          << "give the folder 'vklabel dataset build' wrote, or a scene's labels/bop)";
  return out;
}

std::map<int, std::string> categoryNames(const std::string& root) {
  std::map<int, std::string> names;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(root))
    if (e.path().filename().string().starts_with("coco_") && e.path().extension() == ".json") files.push_back(e.path());
  if (fs::exists(fs::path(root).parent_path() / "coco" / "instances.json"))  // a scene's labels/bop
    files.push_back(fs::path(root).parent_path() / "coco" / "instances.json");
  for (const fs::path& f : files) {
    const Json coco = readJson(f.string());
    for (const Json& c : coco.at("categories")) names[c.at("id").get<int>()] = c.at("name").get<std::string>();
  }
  return names;
}

int bin(double visib_fract) { return std::clamp(int(std::floor(visib_fract * kVisibilityBins)), 0, kVisibilityBins - 1); }

std::string binLabel(int b) {
  std::ostringstream s;
  s.precision(1);
  s << std::fixed << b / double(kVisibilityBins) << "-" << (b + 1) / double(kVisibilityBins);
  return s.str();
}

Json histogram(const std::array<int, kVisibilityBins>& h) { return Json(std::vector<int>(h.begin(), h.end())); }

}  // namespace

DatasetStats computeStats(const std::string& dataset_dir) {
  DatasetStats st;
  st.root = fs::absolute(dataset_dir).lexically_normal().string();
  const auto names = categoryNames(st.root);
  std::map<int, ObjectStats> objects;
  std::map<int, double> visib_sum;
  for (const auto& [split, scenes] : bopScenes(st.root)) {
    SplitStats sp{.split = split, .scenes = int(scenes.size())};
    for (const fs::path& scene : scenes) {
      const Json gt = readJson((scene / "scene_gt.json").string());
      const Json info = readJson((scene / "scene_gt_info.json").string());
      for (const auto& [im, entries] : gt.items()) {
        ++sp.images;
        VKL_CHECK(info.contains(im) && info.at(im).size() == entries.size())
            << (scene / "scene_gt_info.json").string() << ": image " << im << " does not match scene_gt.json";
        for (size_t k = 0; k < entries.size(); ++k) {
          const int obj_id = entries.at(k).at("obj_id").get<int>();
          ObjectStats& o = objects[obj_id];
          o.obj_id = obj_id;
          const Json& gi = info.at(im).at(k);
          if (gi.at("px_count_visib").get<int>() == 0) {
            ++o.hidden;
            continue;
          }
          const double v = gi.at("visib_fract").get<double>();
          ++o.instances;
          ++o.visibility[size_t(bin(v))];
          ++st.visibility[size_t(bin(v))];
          visib_sum[obj_id] += v;
          ++sp.instances;
        }
      }
    }
    st.images += sp.images;
    st.instances += sp.instances;
    st.splits.push_back(sp);
  }
  for (auto& [id, o] : objects) {
    const auto n = names.find(id);
    o.name = n != names.end() ? n->second : "obj_" + padded(id, 6);
    o.mean_visib_fract = o.instances ? visib_sum[id] / o.instances : 0.0;
    st.objects.push_back(o);
  }
  return st;
}

std::string statsText(const DatasetStats& st) {
  std::ostringstream s;
  s << st.root << ": " << st.images << " images, " << st.instances << " visible instances\n";
  for (const SplitStats& sp : st.splits)
    s << "  " << sp.split << ": " << sp.scenes << " scenes, " << sp.images << " images, " << sp.instances
      << " visible instances\n";
  s << "objects (obj_id name: visible instances, not visible, mean visib_fract, visibility histogram 0.0..1.0 in "
    << kVisibilityBins << " bins):\n";
  for (const ObjectStats& o : st.objects) {
    char mean[16];
    std::snprintf(mean, sizeof(mean), "%.2f", o.mean_visib_fract);
    s << "  " << o.obj_id << " " << o.name << ": " << o.instances << ", " << o.hidden << ", " << mean << ", [";
    for (int b = 0; b < kVisibilityBins; ++b) s << (b ? " " : "") << o.visibility[size_t(b)];
    s << "]\n";
  }
  return s.str();
}

std::string statsJson(const DatasetStats& st) {
  Json splits = Json::array(), objects = Json::array();
  for (const SplitStats& sp : st.splits)
    splits.push_back({{"split", sp.split}, {"scenes", sp.scenes}, {"images", sp.images}, {"instances", sp.instances}});
  for (const ObjectStats& o : st.objects)
    objects.push_back({{"obj_id", o.obj_id}, {"name", o.name}, {"instances", o.instances}, {"hidden", o.hidden},
                       {"mean_visib_fract", o.mean_visib_fract}, {"visibility_histogram", histogram(o.visibility)}});
  const Json out = {{"root", st.root}, {"images", st.images}, {"instances", st.instances}, {"splits", splits},
                    {"objects", objects}, {"visibility_histogram", histogram(st.visibility)},
                    {"visibility_bins", kVisibilityBins}};
  return out.dump(2) + "\n";
}

ImageRgb8 renderMontage(const std::string& dataset_dir, int count, int columns, int tile_width) {
  VKL_CHECK(count >= 1 && columns >= 1 && tile_width >= 16) << "montage: count, columns and tile width must be positive";
  struct Item {
    fs::path scene;
    std::string im;
    std::vector<int> obj_ids;
  };
  std::vector<Item> all;
  for (const auto& [split, scenes] : bopScenes(dataset_dir))
    for (const fs::path& scene : scenes) {
      const Json gt = readJson((scene / "scene_gt.json").string());
      for (const auto& [im, entries] : gt.items()) {
        Item it{scene, im, {}};
        for (const Json& e : entries) it.obj_ids.push_back(e.at("obj_id").get<int>());
        all.push_back(std::move(it));
      }
    }
  const int n = std::min<int>(count, int(all.size()));
  columns = std::min(columns, n);
  const int rows = (n + columns - 1) / columns;
  ImageRgb8 montage;
  int tile_height = 0;
  for (int k = 0; k < n; ++k) {
    const Item& it = all[size_t(k) * all.size() / size_t(n)];  // evenly spread
    const std::string im = padded(std::stoi(it.im), 6);
    const ImageRgb8 rgb = io::readPngRgb8((it.scene / "rgb" / (im + ".png")).string());
    ImageU16 ids(rgb.width, rgb.height, 0);
    for (size_t g = 0; g < it.obj_ids.size(); ++g) {
      const fs::path mask = it.scene / "mask_visib" / (im + "_" + padded(int(g), 6) + ".png");
      if (!fs::exists(mask)) continue;
      const ImageGray8 m = io::readPngGray8(mask.string());
      for (size_t i = 0; i < m.data.size() && i < ids.data.size(); ++i)
        if (m.data[i]) ids.data[i] = uint16_t(it.obj_ids[g]);
    }
    const ImageRgb8 tile = exporters::colorLabels(ids, &rgb);
    if (tile_height == 0) {
      tile_height = std::max(1, tile_width * rgb.height / rgb.width);
      montage = ImageRgb8(columns * tile_width, rows * tile_height, 0);
    }
    const int x0 = (k % columns) * tile_width, y0 = (k / columns) * tile_height;
    for (int y = 0; y < tile_height; ++y)  // nearest-neighbour scaling
      for (int x = 0; x < tile_width; ++x) {
        const int u = x * tile.width / tile_width, v = y * tile.height / tile_height;
        for (int c = 0; c < 3; ++c) montage.at(x0 + x, y0 + y, c) = tile.at(u, v, c);
      }
  }
  return montage;
}

void writeStatsPlots(const std::string& dir, const DatasetStats& st) {
  fs::create_directories(dir);
  eval::BarChart per_object{.title = "VISIBLE INSTANCES PER OBJECT", .y_name = "INSTANCES"};
  for (const ObjectStats& o : st.objects) {
    per_object.labels.push_back(std::to_string(o.obj_id) + " " + o.name);
    per_object.values.push_back(o.instances);
  }
  if (!per_object.values.empty()) eval::writeBarChart((fs::path(dir) / "instances_per_object.png").string(), per_object);
  eval::BarChart visibility{.title = "VISIBLE FRACTION OF INSTANCES (VISIB_FRACT)", .y_name = "INSTANCES"};
  for (int b = 0; b < kVisibilityBins; ++b) {
    visibility.labels.push_back(binLabel(b));
    visibility.values.push_back(st.visibility[size_t(b)]);
  }
  eval::writeBarChart((fs::path(dir) / "visibility.png").string(), visibility);
}

}  // namespace vklabel::dataset
