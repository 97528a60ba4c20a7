#include "app/cli.hpp"

#include <exception>
#include <iostream>

namespace bc::app {

int& ExitCode() {
  static int code = 0;
  return code;
}

int RunCli(int argc, char** argv) {
  CLI::App app{"bcstation: behaviour cloning with active perception, evaluation station"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version",
                       std::string(BCSTATION_VERSION) + " (" BCSTATION_GIT_VERSION ")");
  // In the order `--help` lists them; AddDbCommands makes `demos` before
  // AddCollectCommand adds `demos show` to it.
  AddConsoleCommand(app);
  AddDbCommands(app);
  AddCollectCommand(app);
  AddTrainCommands(app);
  AddTrialCommands(app);
  AddTrialsCommands(app);
  AddExperimentCommand(app);
  AddBenchCommand(app);
  AddHwCommands(app);
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      RunDefaultConsole();
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "bcstation: " << e.what() << "\n";
    return 1;
  }
  return ExitCode();
}

}  // namespace bc::app
