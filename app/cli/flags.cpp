#include "app/cli/flags.hpp"

#include <charconv>
#include <cstdio>
#include <limits>

#include "app/common/error.hpp"
#include "drivers/sim/sim_operator.hpp"

namespace bc::app {

CLI::Validator IntIn(std::int64_t lo, std::int64_t hi, std::string why) {
  return CLI::Validator([lo, hi, why](std::string& text) { return IntProblem(text, lo, hi, why); },
                        RangeText(lo, hi), "IntIn");
}

CLI::Validator RecordId() {
  return CLI::Validator(
      [](std::string& text) {
        return IntProblem(text, 1, std::numeric_limits<std::int64_t>::max(), "a record id");
      },
      ">= 1", "RecordId");
}

CLI::Validator Seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (!text.empty() && ec == std::errc() && end == text.data() + text.size()) return "";
        return "'" + text + "' is not a seed (a whole number in [0, 18446744073709551615])";
      },
      "[0, 2^64-1]", "Seed");
}

CLI::Validator SimOperatorName() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (sim::ParseSimOperator(text)) return "";
        return "'" + text + "': use human-like or scripted";
      },
      "human-like|scripted", "SimOperator");
}

CLI::Validator CameraDevice() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool number =
            !text.empty() && text.find_first_not_of("+-0123456789") == std::string::npos;
        if (!number) return "";  // a path
        return IntProblem(text, 0, 255, "a V4L2 camera index; or give a device path");
      },
      "index in [0, 255] or path", "CameraDevice");
}

CLI::Validator RealBetween(double lo, double hi) {
  const auto shown = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  const std::string range = "(" + shown(lo) + ", " + shown(hi) + ")";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double v = 0.0;
        const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (!text.empty() && ec == std::errc() && end == text.data() + text.size() && v > lo &&
            v < hi) {
          return "";
        }
        return "'" + text + "' is not a number in the open interval " + range;
      },
      range, "RealBetween");
}

CLI::Validator WireFaultSpec() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::string why;
        return rehearsal::ParseWireFault(text, why) ? "" : why;
      },
      "KIND@SECONDS", "WireFault");
}

void AddArmOptions(CLI::App& cmd, ArmChoice& choice, bool with_calibration) {
  cmd.add_option("--arm", choice.arm,
                 "sim (the simulator, virtual clock) or rehearsal (the real SSC-32U driver over a "
                 "pty to the simulated board, wall clock)")
      ->check(CLI::IsMember({"sim", "rehearsal"}));
  AddRehearsalOptions(cmd, choice.rehearsal, with_calibration);
}

void AddRehearsalOptions(CLI::App& cmd, RehearsalFlags& flags, bool with_calibration) {
  cmd.add_option("--baud", flags.baud, "rehearsal: the board's baud rate")
      ->check(CLI::IsMember({9600, 38400, 115200}))
      ->default_val(9600);
  cmd.add_option("--wire-fault", flags.wire_faults,
                 "rehearsal: lost-reply@S, garbled@S, unplug@S[+D] or brownout@S[+D], S seconds "
                 "after the arm first moves (repeatable)")
      ->check(WireFaultSpec());
  if (with_calibration) {
    cmd.add_option("--calibration", flags.calibration,
                   "rehearsal: the driver's calibration file (default: the simulated servos' own)");
  }
}

void RequireArm(ArmChoice& choice, const std::string& command, const std::string& hint) {
  if (choice.sim && !choice.arm.empty() && choice.arm != "sim") {
    throw CliError(command + ": --sim and --arm " + choice.arm + " disagree; give one");
  }
  if (choice.sim) choice.arm = "sim";
  if (choice.arm.empty()) throw CliError(command + " needs --sim or --arm rehearsal; " + hint);
  if (!choice.rehearsing() && (!choice.rehearsal.wire_faults.empty())) {
    throw CliError(command + ": --wire-fault needs --arm rehearsal");
  }
}

int& ExitCode() {
  static int code = 0;
  return code;
}

}  // namespace bc::app
