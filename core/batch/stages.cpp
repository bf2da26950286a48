#include "core/batch/stages.h"

#include <algorithm>

#include "core/types/error.h"

namespace vklabel::batch {

const std::vector<Stage>& stageTable() {
  static const std::vector<Stage> table = {
      {.name = "fuse",
       .arguments =
           [](const StageInputs& in) {
             VKL_CHECK(!in.scene->log.empty())
                 << in.scene->where << ": no 'log:' to fuse (add the RGB-D log's path, or drop fuse from --stages)";
             return std::vector<std::string>{"fuse", in.scene->log, "-o", in.scene->path, "--quiet"};
           }},
      {.name = "mesh",
       .arguments =
           [](const StageInputs& in) { return std::vector<std::string>{"mesh", in.scene->path, "--quiet"}; }},
      {.name = "render",
       .arguments = [](const StageInputs& in) { return std::vector<std::string>{"render", in.scene->path}; }},
      {.name = "dataset",
       .per_scene = false,
       .arguments =
           [](const StageInputs& in) {
             std::vector<std::string> args = {"dataset", "build", in.manifest->path, "-o", in.dataset_out};
             // The render stage's markers already vouch for each scene's labels.
             if (in.render_in_batch) args.push_back("--no-render");
             return args;
           }},
  };
  return table;
}

std::vector<const Stage*> parseStages(const std::string& list) {
  const auto& table = stageTable();
  std::vector<const Stage*> chosen;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, end - start);
    start = end + 1;
    const auto it = std::find_if(table.begin(), table.end(), [&](const Stage& s) { return s.name == name; });
    if (it == table.end()) {
      std::string known;
      for (const Stage& s : table) known += (known.empty() ? "" : ", ") + s.name;
      VKL_FAIL() << "--stages: unknown stage '" << name << "' (known: " << known << ")";
    }
    VKL_CHECK(std::find(chosen.begin(), chosen.end(), &*it) == chosen.end()) << "--stages: '" << name << "' given twice";
    chosen.push_back(&*it);
  }
  std::sort(chosen.begin(), chosen.end());  // table order: the table is one array
  return chosen;
}

std::string stageList(const std::vector<const Stage*>& stages) {
  std::string s;
  for (const Stage* st : stages) {
    if (!s.empty()) s += ',';
    s += st->name;
  }
  return s;
}

}  // namespace vklabel::batch
