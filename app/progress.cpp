#include "app/progress.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

namespace bc::app {

std::string Bar(double fraction, int width) {
  if (!std::isfinite(fraction)) fraction = 0.0;
  const int filled = static_cast<int>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  return "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]";
}

std::string Duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", s);
  }
  return buf;
}

namespace {
std::string FormatTime(std::int64_t unix_ms, bool utc) {
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  if (utc) {
    gmtime_r(&t, &tm);
  } else {
    localtime_r(&t, &tm);
  }
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M", &tm);
  return buf;
}
}  // namespace

std::string LocalTime(std::int64_t unix_ms) { return FormatTime(unix_ms, false); }
std::string UtcTime(std::int64_t unix_ms) { return FormatTime(unix_ms, true) + " UTC"; }

std::string MilliMse(double mse) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", mse * 1e3);
  return buf;
}

}  // namespace bc::app
