#include "core/dataset/dataset_job.h"

#include <filesystem>

#include "core/dataset/detail/scene_labels.h"
#include "core/types/error.h"

namespace vklabel::dataset {

namespace fs = std::filesystem;
using detail::Json;
using exporters::detail::padded;

namespace {

// OUT/.scenes/SSSSSS.json: what was placed for scene id S. A scene is kept when its record
// matches the manifest entry and its labels, and every file it lists is there with its size.
struct SceneRecord {
  fs::path file;
  Json value;
  bool exists = false;
};

SceneRecord readRecord(const fs::path& out, int id) {
  SceneRecord r;
  r.file = out / ".scenes" / (padded(id, 6) + ".json");
  if (fs::exists(r.file)) {
    try {
      r.value = exporters::detail::readJson(r.file.string());
      r.exists = r.value.is_object();
    } catch (const Error&) {
      r.exists = false;  // a damaged record: the scene is placed again
    }
  }
  return r;
}

Json recordOf(const ManifestScene& s, const detail::SceneLabels& L) {
  return {{"path", s.path}, {"split", s.split}, {"name", s.name}, {"fingerprint", L.fingerprint}, {"im_ids", L.im_ids}};
}

bool filesIntact(const fs::path& out, const Json& files) {
  for (const auto& [rel, size] : files.items()) {
    std::error_code ec;
    const auto actual = fs::file_size(out / rel, ec);
    if (ec || actual != size.get<uintmax_t>()) return false;
  }
  return true;
}

// Removes what a record placed: its BOP scene folder and its LabelFusion log.
void removePlaced(const fs::path& out, int id, const Json& record) {
  if (!record.is_object()) return;
  if (record.contains("split")) fs::remove_all(out / record.at("split").get<std::string>() / padded(id, 6));
  if (record.contains("name")) fs::remove_all(out / "labelfusion" / "logs" / record.at("name").get<std::string>());
}

}  // namespace

DatasetJobResult buildDataset(const DatasetJobOptions& o, const std::function<const gpu::Context&()>& gpu,
                              const DatasetJobObserver& observer) {
  const Manifest m = loadManifest(o.manifest);
  const std::string out_dir = !o.out_dir.empty() ? fs::absolute(o.out_dir).lexically_normal().string() : m.output;
  VKL_CHECK(!out_dir.empty()) << m.path << ": no output folder: give -o OUT or an 'output:' key in the manifest";
  for (const ManifestScene& s : m.scenes)
    VKL_CHECK(fs::is_directory(s.path)) << s.where << ": scene folder " << s.path << " not found";
  const fs::path out(out_dir);
  fs::create_directories(out / ".scenes");

  // Records of scenes that left the manifest, or whose entry now names another folder or split.
  for (const auto& e : fs::directory_iterator(out / ".scenes")) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".json" || stem.size() != 6 || stem.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const int id = std::stoi(stem);
    const SceneRecord r = readRecord(out, id);
    const bool listed = id < int(m.scenes.size()) && r.exists && r.value.value("path", "") == m.scenes[size_t(id)].path &&
                        r.value.value("split", "") == m.scenes[size_t(id)].split &&
                        r.value.value("name", "") == m.scenes[size_t(id)].name;
    if (!listed) {
      removePlaced(out, id, r.value);
      fs::remove(r.file);
    }
  }

  DatasetJobResult result;
  result.out_dir = out_dir;
  std::vector<detail::PlacedScene> placed;
  for (size_t i = 0; i < m.scenes.size(); ++i) {
    const ManifestScene& s = m.scenes[i];
    const int id = int(i);
    if (o.render_missing) {
      if (observer.rendering) observer.rendering(s);
      render::LabelJobOptions job = o.render;
      job.scene = s.path;
      job.formats = exporters::allFormats();
      job.out_dir.clear();  // SCENE/labels, where the dataset reads them
      try {
        result.rendered_frames += render::runLabelJob(gpu(), job, observer.render).rendered;
      } catch (const Error& e) {
        VKL_FAIL() << s.where << ": " << e.what();
      }
    }
    detail::PlacedScene p{&s, id, detail::inspectLabels(s)};
    SceneRecord r = readRecord(out, id);
    const Json expected = recordOf(s, p.labels);
    bool kept = r.exists && r.value.contains("files") && filesIntact(out, r.value.at("files"));
    if (kept)
      for (const auto& [k, v] : expected.items()) kept = kept && r.value.contains(k) && r.value.at(k) == v;
    SceneOutcome outcome = SceneOutcome::Kept;
    if (!kept) {
      outcome = r.exists ? SceneOutcome::Replaced : SceneOutcome::Added;
      fs::remove(r.file);  // first: a run killed while linking leaves no record, so the scene is placed again
      removePlaced(out, id, r.value);
      removePlaced(out, id, expected);
      std::vector<std::string> files;
      detail::linkTree(p.labels.bop_scene, (out / s.split / padded(id, 6)).string(), out_dir, &files);
      detail::linkTree(p.labels.labelfusion, (out / "labelfusion" / "logs" / s.name).string(), out_dir, &files);
      Json record = expected, sizes = Json::object();
      for (const std::string& f : files) sizes[f] = fs::file_size(out / f);
      record["files"] = sizes;
      exporters::detail::writeJson(r.file.string(), record, 1);
    }
    (outcome == SceneOutcome::Kept ? result.kept : outcome == SceneOutcome::Added ? result.added : result.replaced)++;
    if (observer.scene) observer.scene(s, id, outcome, int(p.labels.im_ids.size()));
    placed.push_back(std::move(p));
  }
  result.objects = detail::writeModels(out_dir, placed);
  result.splits = detail::writeCocoSplits(out_dir, placed);
  detail::writeDatasetFiles(out_dir, placed, observer.warning);
  return result;
}

}  // namespace vklabel::dataset
