#include "core/io/yaml_file.h"

#include <map>

#include "core/io/files.h"
#include "core/types/error.h"

namespace vklabel::io {

namespace {

void refuseBadKeys(const std::string& path, const YAML::Node& node) {
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) refuseBadKeys(path, item);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const int line = kv.first.Mark().line + 1;
    // Our files' keys are names; a '?' complex key (a list or map as a key) would reach the readers'
    // key lookups as a conversion error without a line.
    VKL_CHECK(kv.first.IsScalar()) << path << ":" << line
                                   << ": a key that is a list or a mapping (YAML's '? ' key); keys are names, as in "
                                      "'name: value'";
    const std::string key = kv.first.Scalar();
    const auto [it, fresh] = first_line.emplace(key, line);
    VKL_CHECK(fresh) << path << ":" << line << ": duplicate key '" << key << "' (first at line " << it->second
                     << "); keep one of them";
    refuseBadKeys(path, kv.second);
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
  refuseBadKeys(path, root);
  return root;
}

YAML::Node loadYamlFile(const std::string& path) { return parseYaml(path, readTextFile(path)); }

}  // namespace vklabel::io
