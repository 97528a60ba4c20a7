#pragma once
// The bcstation command line: one Add*Command per subcommand family, each in
// its own app/cmd_*.cpp, wired together by RunCli.
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>

namespace bc::app {

/// A user-facing error: printed as one line "bcstation: <what>", exit 1.
struct CliError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr const char* kDefaultDb = "bcstation.db";

/// Adds `--db FILE` to a subcommand.
inline CLI::Option* AddDbOption(CLI::App& cmd, std::string& db) {
  return cmd.add_option("--db", db, "SQLite store")->default_val(kDefaultDb);
}

/// Exit code of the command that ran (set by callbacks; 0 unless one fails).
int& ExitCode();

void AddDbCommands(CLI::App& app);      // db check, demos list/show     (cmd_db.cpp)
void AddCollectCommand(CLI::App& app);  // collect                       (cmd_collect.cpp)
void AddBenchCommand(CLI::App& app);    // bench                         (cmd_bench.cpp)
void AddHwCommands(CLI::App& app);      // hw check, calibrate           (cmd_hw.cpp)
void AddTrainCommands(CLI::App& app);   // train, models list, model ... (cmd_train.cpp)
void AddTrialCommands(CLI::App& app);   // trial, report                 (cmd_trial.cpp)
void AddTrialsCommands(CLI::App& app);  // trials list, trials show      (cmd_trial.cpp)
void AddConsoleCommand(CLI::App& app);  // console                (console/cmd_console.cpp)
/// `bcstation` with no arguments: the console on the simulated arm, ./bcstation.db.
void RunDefaultConsole();
void AddExperimentCommand(CLI::App& app);  // experiment                    (cmd_experiment.cpp)

/// Parses and runs; returns the process exit code. Never throws.
int RunCli(int argc, char** argv);

}  // namespace bc::app
