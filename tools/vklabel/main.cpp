// vklabel: RGB-D logs in, labelled training data out. One command, many subcommands.
#include <cstdio>
#include <exception>

#include "core/types/error.h"
#include "tools/vklabel/commands.h"

int main(int argc, char** argv) {
  using namespace vklabel::cli;
  CLI::App app{
      "vklabel - turns RGB-D videos of cluttered scenes into labelled training data "
      "(per-pixel object labels and 6-DoF poses for every frame)."};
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
  registerAlign(app, global);
  registerLibrary(app, global);
  registerBench(app, global);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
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
