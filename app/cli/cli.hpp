#pragma once
// The bcstation command line: one Add*Command per command a user types, each
// in the app/cli/ file named after it, wired together by RunCli.
#include <CLI/CLI.hpp>

namespace bc::app {

void AddDbCommands(CLI::App& app);      // db check, db migrate           (db.cpp)
void AddDemosCommands(CLI::App& app);   // demos list, exclude, include   (demos.cpp)
void AddCollectCommand(CLI::App& app);  // collect, demos show            (collect.cpp)
void AddReplayCommand(CLI::App& app);   // demos replay                  (replay.cpp)
void AddBenchCommand(CLI::App& app);    // bench                          (bench.cpp)
void AddHwCommands(CLI::App& app);      // hw check, calibrate            (hw.cpp)
void AddTrainCommands(CLI::App& app);   // train, models list, model ...  (train.cpp)
void AddTrialCommands(CLI::App& app);   // trial                          (trial.cpp)
void AddTrialsCommands(CLI::App& app);  // trials list, trials show       (trials.cpp)
void AddReportCommand(CLI::App& app);   // report, --figure, --card       (report.cpp)
void AddConsoleCommand(CLI::App& app);  // console                        (console.cpp)
/// `bcstation` with no arguments: the console on the simulated arm, ./bcstation.db.
void RunDefaultConsole();
void AddExperimentCommand(CLI::App& app);  // experiment                     (experiment.cpp)
void AddClusterCommands(CLI::App& app);    // experiment work|slurm, db merge (cluster.cpp)
void AddDatasetCommands(CLI::App& app);    // dataset export|import|info     (dataset.cpp)

/// Parses and runs; returns the process exit code. Never throws.
int RunCli(int argc, char** argv);

}  // namespace bc::app
