#pragma once
// The one YAML parse of every file vklabel reads (scene.yaml, objects.yaml, object_data.yaml,
// camera files): errors name the file and line, and a mapping with the same key twice is refused
// (yaml-cpp keeps both and lookups see only one: a silent misread of the other), as is a key that
// is a list or a mapping.
#include <string>

#include <yaml-cpp/yaml.h>

namespace vklabel::io {

// `text` is the content of `path` (the name is for messages).
YAML::Node parseYaml(const std::string& path, const std::string& text);
// Reads and parses `path`; a missing or unreadable file is an error naming it.
YAML::Node loadYamlFile(const std::string& path);

}  // namespace vklabel::io
