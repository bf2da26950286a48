// vklabel: RGB-D logs in, labelled training data out. One command, many subcommands.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "core/types/error.h"
#include "tools/vklabel/commands.h"

namespace {

// Optimal string alignment distance: edits, with a swap of neighbours as one ("tabel" -> "table").
size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::vector<size_t>> d(a.size() + 1, std::vector<size_t>(b.size() + 1));
  for (size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (size_t i = 1; i <= a.size(); ++i)
    for (size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] != b[j - 1])});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

// "align " for `vklabel align`, "" for vklabel itself: how a message names the command.
std::string commandWords(const CLI::App* app) {
  std::string words;
  for (; app->get_parent(); app = app->get_parent()) words = app->get_name() + " " + words;
  return words;
}

// CLI11 answers a mistyped command with "A subcommand is required" (or an extras error) and never
// names the word it could not place; this names it and the nearest command. Returns "" where the
// error is not about a command name.
std::string commandError(const CLI::App& root) {
  const CLI::App* app = &root;  // the deepest command that was recognised
  while (!app->get_subcommands().empty()) app = app->get_subcommands().front();
  const auto commands = app->get_subcommands([](const CLI::App* c) { return !c->get_name().empty(); });
  if (commands.empty()) return "";
  std::string names;
  for (const CLI::App* c : commands) names += (names.empty() ? "" : ", ") + c->get_name();
  std::string word;
  for (const std::string& w : app->remaining())
    if (!w.empty() && w[0] != '-') {
      word = w;
      break;
    }
  const std::string help = "(vklabel " + commandWords(app) + "--help)";
  if (word.empty()) {
    if (app->get_require_subcommand_min() == 0) return "";
    return "vklabel " + commandWords(app) + "needs a command: " + names + " " + help;
  }
  const CLI::App* best = nullptr;
  size_t best_distance = 0;
  for (const CLI::App* c : commands) {
    const size_t d = c->get_name().rfind(word, 0) == 0 ? 0 : editDistance(word, c->get_name());
    if (!best || d < best_distance) best = c, best_distance = d;
  }
  const std::string message = "unknown " + commandWords(app) + "command '" + word + "'";
  if (best_distance <= std::max<size_t>(2, word.size() / 3))
    return message + "; did you mean '" + best->get_name() + "'?";
  return message + "; commands: " + names + " " + help;
}

// --help shows each option's default as CLI11 captured it from the bound variable, except where
// that value is a sentinel: a required option's, an empty list, -1 ("not given"), or a value the
// help text explains in words ("(default: hardware threads)").
void hideSentinelDefaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    const std::string value = o->get_default_str(), help = o->get_description();
    if (o->get_required() || value == "[]" || value == "-1" || help.find("(default") != std::string::npos ||
        help.find("default:") != std::string::npos)
      o->default_str("");
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) hideSentinelDefaults(*sub);
}

// CLI11's number checks let NaN and infinity through (every comparison with NaN is false), so every
// floating-point option of every command refuses them here, in one place.
void requireFiniteNumbers(CLI::App& app) {
  const CLI::Validator finite(
      [](const std::string& value) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || std::isfinite(v)) return {};
        return "'" + value + "' is not a finite number";
      },
      "", "finite");
  for (CLI::Option* o : app.get_options())
    if (o->get_type_name().find("FLOAT") != std::string::npos) o->check(finite);
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) requireFiniteNumbers(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vklabel::cli;
  CLI::App app{
      "vklabel - turns RGB-D videos of cluttered scenes into labelled training data "
      "(per-pixel object labels and 6-DoF poses for every frame)."};
  // Every option of every command shows its default in --help (subcommands inherit this).
  app.option_defaults()->always_capture_default();
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every subcommand");
  GlobalOptions global;
  app.add_option("--device", global.device,
                 "Vulkan device by name substring or index (see 'vklabel devices'); "
                 "default: $VKLABEL_DEVICE, else the first discrete GPU, else lavapipe");
  app.add_flag("--validation", global.validation,
               "Enable the Khronos validation layer and fail on any message");

  registerDevices(app, global);
  registerInfo(app, global);
  registerConvert(app, global);
  registerEval(app, global);
  registerSynth(app, global);
  registerRender(app, global);
  registerFuse(app, global);
  registerScan(app, global);
  registerAlign(app, global);
  registerLibrary(app, global);
  registerRecord(app, global);
  registerMesh(app, global);
  registerDataset(app, global);
  registerBatch(app, global);
  registerStats(app, global);
  registerBench(app, global);
  hideSentinelDefaults(app);
  requireFiniteNumbers(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const std::string message = commandError(app); !message.empty()) {
      std::fprintf(stderr, "vklabel: error: %s\n", message.c_str());
      return 1;
    }
    return app.exit(e);
  } catch (const vklabel::Error& e) {
    std::fprintf(stderr, "vklabel: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vklabel: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
