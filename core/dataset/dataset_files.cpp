// The per-dataset files, rebuilt from every placed scene on each run: COCO per split, models,
// BOP's test targets, camera.json and dataset_info.md.
#include <filesystem>
#include <map>
#include <sstream>

#include "core/dataset/detail/scene_labels.h"
#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::dataset::detail {

namespace fs = std::filesystem;
using exporters::detail::padded;
using exporters::detail::readJson;
using exporters::detail::writeJson;
using exporters::detail::writeText;

namespace {

constexpr double kTargetMinVisibFract = 0.1;  // BOP19 localisation targets (bop_toolkit visib_gt_min)

std::string sceneFolder(const PlacedScene& p) { return p.entry->split + "/" + padded(p.id, 6); }

}  // namespace

std::vector<SplitSummary> writeCocoSplits(const std::string& out, const std::vector<PlacedScene>& scenes) {
  // One category list for every split: the union over all scenes, so a class id means one
  // category in each file.
  std::vector<Json> cocos;
  std::map<int, std::pair<Json, std::string>> categories;  // id -> category, where first seen
  for (const PlacedScene& p : scenes) {
    cocos.push_back(readJson(p.labels.coco_file));
    for (const Json& c : cocos.back().at("categories")) {
      auto [it, inserted] = categories.try_emplace(c.at("id").get<int>(), c, p.entry->where);
      VKL_CHECK(inserted || it->second.first.at("name") == c.at("name"))
          << p.entry->where << ": category " << c.at("id") << " is '" << c.at("name").get<std::string>() << "' but '"
          << it->second.first.at("name").get<std::string>() << "' at " << it->second.second
          << " (give the scenes one object library)";
    }
  }
  Json category_list = Json::array();
  for (auto& [id, c] : categories) category_list.push_back(c.first);

  std::vector<SplitSummary> summaries;
  for (const std::string& split : splitNames()) {
    SplitSummary sum{.split = split};
    Json images = Json::array(), annotations = Json::array();
    long long next_annotation = 1;
    for (size_t k = 0; k < scenes.size(); ++k) {
      const PlacedScene& p = scenes[k];
      if (p.entry->split != split) continue;
      ++sum.scenes;
      for (const Json& im : cocos[k].at("images")) {
        const int im_id = im.at("id").get<int>();
        images.push_back({{"id", p.id * kImagesPerScene + im_id},
                          {"file_name", sceneFolder(p) + "/rgb/" + padded(im_id, 6) + ".png"},
                          {"width", im.at("width")},
                          {"height", im.at("height")},
                          {"scene_id", p.id},
                          {"im_id", im_id}});
      }
      for (const Json& a : cocos[k].at("annotations")) {
        Json entry = a;
        entry["id"] = next_annotation++;
        entry["image_id"] = p.id * kImagesPerScene + a.at("image_id").get<long long>();
        annotations.push_back(std::move(entry));
      }
    }
    if (sum.scenes == 0) continue;
    sum.images = int(images.size());
    sum.annotations = int(annotations.size());
    const Json file = {{"info", {{"description", "vklabel dataset build: split " + split}, {"version", "1.0"}}},
                       {"licenses", Json::array()},
                       {"categories", category_list},
                       {"images", images},
                       {"annotations", annotations}};
    writeJson((fs::path(out) / ("coco_" + split + ".json")).string(), file, 2);
    summaries.push_back(sum);
  }
  return summaries;
}

int writeModels(const std::string& out, const std::vector<PlacedScene>& scenes) {
  const fs::path models = fs::path(out) / "models";
  fs::create_directories(models);
  Json info = Json::object();
  std::map<std::string, std::string> first;  // obj_id -> where its model came from
  for (const PlacedScene& p : scenes) {
    const Json scene_info = readJson((fs::path(p.labels.bop_models) / "models_info.json").string());
    for (const auto& [obj_id, entry] : scene_info.items()) {
      const std::string name = "obj_" + padded(std::stoi(obj_id), 6) + ".ply";
      const fs::path src = fs::path(p.labels.bop_models) / name, dst = models / name;
      auto [it, inserted] = first.try_emplace(obj_id, p.entry->where);
      if (inserted) {
        std::error_code ec;
        fs::create_hard_link(src, dst, ec);
        if (ec) fs::copy_file(src, dst);
        info[obj_id] = entry;
      } else {
        VKL_CHECK(info[obj_id] == entry && io::readFileBytes(dst.string()) == io::readFileBytes(src.string()))
            << p.entry->where << ": obj_id " << obj_id << " has another model (" << src.string() << ") than at "
            << it->second << "; one obj_id must be one mesh in every scene (give the scenes one object library)";
      }
    }
  }
  Json sorted = Json::object();  // by numeric obj_id, as bop_toolkit writes it
  std::map<int, Json> by_id;
  for (const auto& [k, v] : info.items()) by_id[std::stoi(k)] = v;
  for (const auto& [k, v] : by_id) sorted[std::to_string(k)] = v;
  writeJson((models / "models_info.json").string(), sorted, 1);
  return int(by_id.size());
}

void writeDatasetFiles(const std::string& out, const std::vector<PlacedScene>& scenes,
                       const std::function<void(const std::string&)>& warning) {
  Json targets = Json::array();
  for (const PlacedScene& p : scenes) {
    if (p.entry->split != "test") continue;
    const Json gt = readJson(p.labels.bop_scene + "/scene_gt.json");
    const Json gt_info = readJson(p.labels.bop_scene + "/scene_gt_info.json");
    for (int im : p.labels.im_ids) {
      std::map<int, int> count;  // obj_id -> instances visible enough
      const Json& g = gt.at(std::to_string(im));
      const Json& gi = gt_info.at(std::to_string(im));
      for (size_t k = 0; k < g.size(); ++k)
        if (gi.at(k).at("visib_fract").get<double>() >= kTargetMinVisibFract) ++count[g.at(k).at("obj_id").get<int>()];
      for (const auto& [obj_id, n] : count)
        targets.push_back({{"im_id", im}, {"inst_count", n}, {"obj_id", obj_id}, {"scene_id", p.id}});
    }
  }
  writeJson((fs::path(out) / "test_targets_bop19.json").string(), targets, 1);

  // camera.json: BOP keeps it for sensor simulation; per-image K stays in scene_camera.json.
  Json camera;
  std::string camera_from;
  for (const PlacedScene& p : scenes) {
    const Json sc = readJson(p.labels.bop_scene + "/scene_camera.json");
    const Json& first = sc.at(std::to_string(p.labels.im_ids.front()));
    const Json& K = first.at("cam_K");
    const Json im = readJson(p.labels.coco_file).at("images").at(0);
    const Json c = {{"cx", K.at(2)}, {"cy", K.at(5)}, {"depth_scale", first.at("depth_scale")},
                    {"fx", K.at(0)}, {"fy", K.at(4)}, {"height", im.at("height")}, {"width", im.at("width")}};
    if (camera.is_null()) {
      camera = c;
      camera_from = p.entry->where;
    } else if (c != camera && warning) {
      warning(p.entry->where + ": its camera differs from the one in camera.json (from " + camera_from +
              "); each image's own K is in its scene_camera.json");
    }
  }
  writeJson((fs::path(out) / "camera.json").string(), camera, 1);

  std::ostringstream md;
  md << "# Dataset made by vklabel dataset build\n\n"
     << "BOP scenewise format (bop_toolkit docs/bop_datasets_format.md); COCO instance segmentation per split in\n"
     << "`coco_SPLIT.json` (file names relative to this folder); LabelFusion's layout per log in\n"
     << "`labelfusion/logs/NAME/`. Made from the scenes below (vklabel docs/dataset.md).\n\n"
     << "| scene_id | split | name | images | source |\n|---|---|---|---|---|\n";
  for (const PlacedScene& p : scenes)
    md << "| " << padded(p.id, 6) << " | " << p.entry->split << " | " << p.entry->name << " | "
       << p.labels.im_ids.size() << " | " << p.entry->path << " |\n";
  writeText((fs::path(out) / "dataset_info.md").string(), md.str());
}

}  // namespace vklabel::dataset::detail
