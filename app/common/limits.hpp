#pragma once
// The station's caps on what one command or sweep may ask for, with why, and
// the range rule every whole-number value passes: a flag as typed (the
// command line's validators, app/cli/flags.hpp) or a stored sweep's settings.
// A failure is one line: "--trials: -5 is not a whole number in [0, 1000]".
#include <cstdint>
#include <string>
#include <string_view>

namespace bc::app {

/// Most demos one command records or one sweep's pool holds, and why.
inline constexpr std::int64_t kMaxDemos = 1000;
inline constexpr const char* kMaxDemosWhy =
    "1000 demos are over 1 GB of store, 12 times the paper's 80-demo pool; split a larger "
    "study into parts";
/// Largest demo count of a sweep: the pool keeps 20% for validation and test.
inline constexpr std::int64_t kMaxCount = kMaxDemos * 8 / 10;
inline constexpr const char* kMaxCountWhy =
    "a pool holds at most 1000 demos and keeps 20% of them for validation and test";
/// Smallest pool: one demo each to train, validate and test on.
inline constexpr std::int64_t kMinPool = 3;
/// Most trials per model and placement in one command or sweep cell.
inline constexpr std::int64_t kMaxTrials = 1000;
/// Most cells of one sweep (counts x reps x seeds): also Slurm's default
/// MaxArraySize, so one job array holds any sweep.
inline constexpr std::int64_t kMaxCells = 1000;
/// Most trials of one sweep, all cells and placements together.
inline constexpr std::int64_t kMaxSweepTrials = 100000;
inline constexpr const char* kMaxSweepTrialsWhy =
    "100,000 ten-second trials are 11.6 days of a real arm's time; split a larger study into "
    "experiments";
/// Most training epochs and Adam steps of one model.
inline constexpr std::int64_t kMaxEpochs = 10000;
inline constexpr std::int64_t kMaxMinSteps = 10000000;

/// "[lo, hi]".
std::string RangeText(std::int64_t lo, std::int64_t hi);
/// "" when `text` is a whole number in [lo, hi], else what is wrong with it
/// (without a flag's name); `why`, when given, follows the range.
std::string IntProblem(std::string_view text, std::int64_t lo, std::int64_t hi,
                       std::string_view why = "");
/// The same rule for a value that did not come from the command line (a stored
/// sweep's settings): throws CliError "FLAG: VALUE is not a whole number in [lo, hi]".
void RequireIntIn(std::string_view flag, std::int64_t value, std::int64_t lo, std::int64_t hi,
                  std::string_view why = "");

}  // namespace bc::app
