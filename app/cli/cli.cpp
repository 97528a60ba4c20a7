#include "app/cli/cli.hpp"

#include <bc_git_version.hpp>  // generated at every build (cmake/GitVersion.cmake)
#include <exception>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "app/cli/flags.hpp"

namespace bc::app {

int RunCli(int argc, char** argv) {
  CLI::App app{"bcstation: behaviour cloning with active perception, evaluation station"};
  app.require_subcommand(0, 1);
  // One line, like every other refusal (README: "Bad input ... gets one line").
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "bcstation: " + std::string(e.what()) + "\n";
  });
  app.set_version_flag("--version",
                       std::string(BCSTATION_VERSION) + " (" BCSTATION_GIT_VERSION ")");
  // In the order `--help` lists them; AddDemosCommands makes `demos` before
  // AddCollectCommand adds `demos show` to it.
  AddConsoleCommand(app);
  AddDbCommands(app);
  AddDemosCommands(app);
  AddCollectCommand(app);
  AddReplayCommand(app);
  AddTrainCommands(app);
  AddTrialCommands(app);
  AddReportCommand(app);
  AddTrialsCommands(app);
  AddExperimentCommand(app);
  AddClusterCommands(app);  // adds to experiment and db
  AddDatasetCommands(app);
  AddBenchCommand(app);
  AddHwCommands(app);
  // The top-level command is the console: `bcstation [console flags]` runs
  // `bcstation console [console flags]` (--help and --version stay top-level).
  std::vector<char*> args(argv, argv + argc);
  static char console_name[] = "console";
  if (argc > 1 && argv[1][0] == '-' && std::string_view(argv[1]) != "--help" &&
      std::string_view(argv[1]) != "-h" && std::string_view(argv[1]) != "--version") {
    args.insert(args.begin() + 1, console_name);
  }
  try {
    app.parse(static_cast<int>(args.size()), args.data());
    if (app.get_subcommands().empty()) {
      RunDefaultConsole();
    }
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every refusal of a flag exits 1, as the
    // station's own refusals do (CLI11's own codes, 105 and up, are not ours).
    return app.exit(e) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bcstation: " << e.what() << "\n";
    return 1;
  }
  return ExitCode();
}

}  // namespace bc::app
