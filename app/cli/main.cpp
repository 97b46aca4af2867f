// peduncle: the command line of Peduncle Studio. Parses, then calls peduncle_core.

#include <iostream>
#include <new>

#include "Commands.h"
#include "PipelineOptions.h"

int main(int argc, char** argv) {
  using namespace peduncle::cli;
  CLI::App app{"peduncle: find the peduncle of a sweet pepper in a fused RGB-D point cloud"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "peduncle " PEDUNCLE_VERSION);
  Runner run;
  addInfoCommand(app, run);
  addConvertCommand(app, run);
  addFeaturesCommand(app, run);
  addTrainCommand(app, run);
  addPredictCommand(app, run);
  addEvaluateCommand(app, run);
  addGenerateCommand(app, run);
  addStatsCommand(app, run);
  addTuneCommand(app, run);
  addReproduceCommand(app, run);
  addCutposeCommand(app, run);
  // Every command that reads clouds takes --scale (most through the shared options already).
  for (CLI::App* sub : app.get_subcommands([](CLI::App* s) { return s->get_name() != "generate"; }))
    addScaleOption(sub);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and usage hint to stderr
    return kExitUsage;
  }
  if (!run)
    return kExitUsage;
  try {
    return run();
  } catch (const std::bad_alloc&) {
    return failInput("not enough memory for this input (try a larger --voxel or --max-samples)");
  } catch (const std::exception& e) {
    // Every expected failure is reported by the command with its file and reason; this is a bug.
    return failInput(std::string("internal error: ") + e.what() + " (please report it)");
  }
}

namespace peduncle::cli {
int failInput(const std::string& message) {
  std::cerr << "peduncle: " << message << "\n";
  return kExitBadInput;
}

int failInput(const core::Error& error) {
  std::string message = error.message();
  if (error.remedy == core::ErrorRemedy::RemapLabels)
    message += "; `peduncle convert IN OUT --map FROM=TO` writes a copy with the ids remapped";
  return failInput(message);
}
}  // namespace peduncle::cli
