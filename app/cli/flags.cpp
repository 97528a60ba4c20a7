#include "app/cli/flags.hpp"

#include <charconv>
#include <cstdio>
#include <limits>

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

int& ExitCode() {
  static int code = 0;
  return code;
}

}  // namespace bc::app
