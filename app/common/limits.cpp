#include "app/common/limits.hpp"

#include <charconv>

#include "app/common/error.hpp"

namespace bc::app {

std::string RangeText(std::int64_t lo, std::int64_t hi) {
  return "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

std::string IntProblem(std::string_view text, std::int64_t lo, std::int64_t hi,
                       std::string_view why) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  const bool whole = !text.empty() && end == text.data() + text.size() &&
                     (ec == std::errc() || ec == std::errc::result_out_of_range);
  if (whole && ec == std::errc() && v >= lo && v <= hi) return "";
  std::string msg = "'" + std::string(text) + "' is not a whole number in " + RangeText(lo, hi);
  if (whole) msg = std::string(text) + " is not in " + RangeText(lo, hi);
  if (!why.empty()) msg += " (" + std::string(why) + ")";
  return msg;
}

void RequireIntIn(std::string_view flag, std::int64_t value, std::int64_t lo, std::int64_t hi,
                  std::string_view why) {
  const std::string problem = IntProblem(std::to_string(value), lo, hi, why);
  if (!problem.empty()) throw CliError(std::string(flag) + ": " + problem);
}

}  // namespace bc::app
