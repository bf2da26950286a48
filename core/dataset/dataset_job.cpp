#include "core/dataset/dataset_job.h"

#include <algorithm>
#include <filesystem>

#include "core/dataset/detail/scene_labels.h"
#include "core/io/generation.h"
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

}  // namespace

DatasetJobResult buildDataset(const DatasetJobOptions& o, const std::function<const gpu::Context&()>& gpu,
                              const DatasetJobObserver& observer) {
  const Manifest m = loadManifest(o.manifest);
  const std::string out_dir = !o.out_dir.empty() ? fs::absolute(o.out_dir).lexically_normal().string() : m.output;
  VKL_CHECK(!out_dir.empty()) << m.path << ": no output folder: give -o OUT or an 'output:' key in the manifest";
  for (const ManifestScene& s : m.scenes)
    VKL_CHECK(fs::is_directory(s.path)) << s.where << ": scene folder " << s.path << " not found";
  const fs::path out(out_dir);
  // The dataset is one generation of OUT (io/generation.h), built whole in a new folder and
  // switched in at the end: a kill or full disk leaves the previous dataset. A kept scene's files
  // are linked from the previous generation, the others from the scene's labels.
  io::Generation generation(out_dir, io::CarryOver::Nothing);
  const fs::path next(generation.dir());

  DatasetJobResult result;
  result.out_dir = out_dir;
  std::vector<detail::PlacedScene> placed;
  try {
    fs::create_directories(next / ".scenes");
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
      const SceneRecord r = readRecord(out, id);
      const Json expected = recordOf(s, p.labels);
      bool kept = r.exists && r.value.contains("files") && filesIntact(out, r.value.at("files"));
      if (kept)
        for (const auto& [k, v] : expected.items()) kept = kept && r.value.contains(k) && r.value.at(k) == v;
      const SceneOutcome outcome = kept ? SceneOutcome::Kept : r.exists ? SceneOutcome::Replaced : SceneOutcome::Added;
      const std::string bop = s.split + "/" + padded(id, 6), labelfusion = "labelfusion/logs/" + s.name;
      std::vector<std::string> files;
      detail::linkTree(kept ? (out / bop).string() : p.labels.bop_scene, (next / bop).string(), next.string(), &files);
      detail::linkTree(kept ? (out / labelfusion).string() : p.labels.labelfusion, (next / labelfusion).string(),
                       next.string(), &files);
      std::sort(files.begin(), files.end());  // the record is the same whatever order the folders list in
      Json record = expected, sizes = Json::object();
      for (const std::string& f : files) sizes[f] = fs::file_size(next / f);
      record["files"] = sizes;
      exporters::detail::writeJson((next / ".scenes" / (padded(id, 6) + ".json")).string(), record, 1);
      (outcome == SceneOutcome::Kept ? result.kept : outcome == SceneOutcome::Added ? result.added : result.replaced)++;
      if (observer.scene) observer.scene(s, id, outcome, int(p.labels.im_ids.size()));
      placed.push_back(std::move(p));
    }
    result.objects = detail::writeModels(next.string(), placed);
    result.splits = detail::writeCocoSplits(next.string(), placed);
    detail::writeDatasetFiles(next.string(), placed, observer.warning);
  } catch (const fs::filesystem_error& e) {  // linking or copying labels (a full disk): the old dataset stays
    VKL_FAIL() << (e.path2().empty() ? e.path1() : e.path2()).string() << ": " << e.code().message() << " ("
               << out_dir << " is left as it was)";
  }
  generation.commit();
  return result;
}

}  // namespace vklabel::dataset
