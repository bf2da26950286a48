#include "core/dataset/manifest.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "core/io/yaml_file.h"
#include "core/types/error.h"

namespace vklabel::dataset {

namespace fs = std::filesystem;

const std::vector<std::string>& splitNames() {
  static const std::vector<std::string> names = {"train", "val", "test"};
  return names;
}

namespace {

std::string at(const std::string& path, const YAML::Node& node) {
  return path + ":" + std::to_string(node.Mark().line + 1);
}

std::string scalar(const YAML::Node& node, const std::string& where, const std::string& key) {
  VKL_CHECK(node.IsScalar() && !node.as<std::string>().empty()) << where << ": '" << key << "' must be a non-empty text";
  return node.as<std::string>();
}

std::string resolve(const std::string& value, const fs::path& folder) {
  return (folder / value).lexically_normal().string();
}

}  // namespace

Manifest loadManifest(const std::string& path) {
  VKL_CHECK(fs::is_regular_file(path)) << path << ": manifest not found";
  const YAML::Node root = io::loadYamlFile(path);
  Manifest m;
  m.path = fs::absolute(path).lexically_normal().string();
  const fs::path folder = fs::path(m.path).parent_path();
  VKL_CHECK(root.IsMap()) << path << ": expected a map with 'scenes:' (docs/dataset.md)";
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    VKL_CHECK(key == "scenes" || key == "output")
        << at(path, kv.first) << ": unknown key '" << key << "' (known: scenes, output)";
  }
  if (root["output"]) m.output = resolve(scalar(root["output"], at(path, root["output"]), "output"), folder);
  const YAML::Node scenes = root["scenes"];
  VKL_CHECK(scenes && scenes.IsSequence() && scenes.size() > 0)
      << path << ": 'scenes:' must be a non-empty list of {path, split, name}";
  std::map<std::string, std::string> names, paths;  // -> where first seen
  for (const YAML::Node& e : scenes) {
    ManifestScene s;
    s.line = e.Mark().line + 1;
    const std::string where = path + ":" + std::to_string(s.line);
    VKL_CHECK(e.IsMap()) << where << ": a scene entry must be a map {path, split, name}";
    for (const auto& kv : e) {
      const std::string key = kv.first.as<std::string>();
      VKL_CHECK(key == "path" || key == "split" || key == "name" || key == "log")
          << at(path, kv.first) << ": unknown key '" << key << "' (known: path, split, name, log)";
    }
    VKL_CHECK(e["path"]) << where << ": scene without 'path'";
    s.path = resolve(scalar(e["path"], where, "path"), folder);
    while (s.path.size() > 1 && s.path.back() == '/') s.path.pop_back();
    VKL_CHECK(e["split"]) << where << ": scene '" << s.path << "' without 'split' (train, val or test)";
    s.split = scalar(e["split"], where, "split");
    const auto& splits = splitNames();
    VKL_CHECK(std::find(splits.begin(), splits.end(), s.split) != splits.end())
        << at(path, e["split"]) << ": unknown split '" << s.split << "' (known: train, val, test)";
    s.name = e["name"] ? scalar(e["name"], where, "name") : fs::path(s.path).filename().string();
    VKL_CHECK(s.name.find_first_of("/ \t") == std::string::npos && s.name[0] != '.')
        << where << ": name '" << s.name << "' must not contain '/' or blanks nor start with '.' (it names folders)";
    if (e["log"]) s.log = resolve(scalar(e["log"], where, "log"), folder);
    s.where = where + ": scene '" + s.name + "'";
    auto [n, new_name] = names.try_emplace(s.name, where);
    VKL_CHECK(new_name) << where << ": scene name '" << s.name << "' is already used at " << n->second
                        << " (give one of them another 'name:')";
    auto [p, new_path] = paths.try_emplace(s.path, where);
    VKL_CHECK(new_path) << where << ": scene folder " << s.path << " is already listed at " << p->second;
    m.scenes.push_back(std::move(s));
  }
  return m;
}

}  // namespace vklabel::dataset
