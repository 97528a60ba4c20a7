#pragma once
// The flags every subcommand shares: `--db`, and the validators that check a
// value on the text as typed, before CLI11 converts it, so "-1" never wraps
// around into an unsigned seed, "1e3" or "0x10" is not read as something
// else, and a given value is always checked (no sentinel stands for "not
// given"). A failure is one line naming the flag (app/common/limits.hpp).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "app/common/limits.hpp"
#include "app/services/rehearsal.hpp"

namespace bc::app {

inline constexpr const char* kDefaultDb = "bcstation.db";

/// Adds `--db FILE` to a subcommand.
inline CLI::Option* AddDbOption(CLI::App& cmd, std::string& db) {
  return cmd.add_option("--db", db, "SQLite store")->default_val(kDefaultDb);
}

/// A whole number in [lo, hi]; `why`, when given, follows the range in the message.
CLI::Validator IntIn(std::int64_t lo, std::int64_t hi, std::string why = "");
/// The id of a stored record: a whole number in [1, 2^63-1].
CLI::Validator RecordId();
/// A seed: a whole number in [0, 2^64-1], without a sign.
CLI::Validator Seed();
/// A simulated operator: human-like or scripted.
CLI::Validator SimOperatorName();
/// A real number strictly between lo and hi.
CLI::Validator RealBetween(double lo, double hi);
/// A camera: a V4L2 index in [0, 255] (digits only, as the driver reads it),
/// or a device or video file path; "-1" is neither.
CLI::Validator CameraDevice();

/// Where a simulated command runs: `--sim` (the simulator on a virtual
/// clock, as fast as it goes) or `--arm sim|rehearsal` (rehearsal: the real
/// SSC-32U driver over a pty to the simulated board, on the wall clock), with
/// the rehearsal's `--baud`, `--wire-fault` (repeatable) and, unless the
/// command has its own, `--calibration`.
struct ArmChoice {
  bool sim = false;
  std::string arm;
  RehearsalFlags rehearsal;
  bool rehearsing() const { return arm == kRehearsalDriver; }
};
/// A wire fault spec (drivers/rehearsal/wire_fault.hpp).
CLI::Validator WireFaultSpec();
void AddArmOptions(CLI::App& cmd, ArmChoice& choice, bool with_calibration = true);
/// The rehearsal's `--baud`, `--wire-fault` and (when asked) `--calibration` alone.
void AddRehearsalOptions(CLI::App& cmd, RehearsalFlags& flags, bool with_calibration = true);
/// Refuses (CliError) a command given neither `--sim` nor `--arm`, or both
/// with different arms; `hint` ends the first message.
void RequireArm(ArmChoice& choice, const std::string& command, const std::string& hint);

/// Exit code of the command that ran (set by callbacks; 0 unless one fails).
int& ExitCode();

}  // namespace bc::app
