#include "core/io/yaml_file.h"

#include <map>

#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::io {

namespace {

void refuseDuplicateKeys(const std::string& path, const YAML::Node& node) {
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) refuseDuplicateKeys(path, item);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    if (kv.first.IsScalar()) {
      const std::string key = kv.first.Scalar();
      const int line = kv.first.Mark().line + 1;
      const auto [it, fresh] = first_line.emplace(key, line);
      VKL_CHECK(fresh) << path << ":" << line << ": duplicate key '" << key << "' (first at line " << it->second
                       << "); keep one of them";
    }
    refuseDuplicateKeys(path, kv.second);
  }
}

}  // namespace

YAML::Node parseYaml(const std::string& path, const std::string& text) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    VKL_FAIL() << path << ":" << e.mark.line + 1 << ": YAML syntax error: " << e.msg;
  }
  refuseDuplicateKeys(path, root);
  return root;
}

YAML::Node loadYamlFile(const std::string& path) { return parseYaml(path, readTextFile(path)); }

}  // namespace vklabel::io
