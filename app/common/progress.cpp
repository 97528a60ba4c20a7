#include "app/common/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace bc::app {

namespace {
constexpr auto kTerminalEvery = std::chrono::milliseconds(200);
constexpr auto kLogEvery = std::chrono::seconds(10);
}  // namespace

ProgressLine::ProgressLine(bool enabled) : ProgressLine(enabled, isatty(fileno(stderr)) != 0) {}

void ProgressLine::Update(const std::string& text, bool force, double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    if (!force && shown_ && now - last_ < kTerminalEvery) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\r%-100s", text.substr(0, 100).c_str());
    std::fflush(stderr);
    return;
  }
  const int decile = std::isfinite(fraction) && fraction >= 0
                         ? static_cast<int>(std::min(fraction, 1.0) * 10)
                         : -1;
  const bool first = last_ == std::chrono::steady_clock::time_point{};
  if (force || first || now - last_ >= kLogEvery || decile > decile_) {
    last_ = now;
    decile_ = std::max(decile_, decile);
    WriteLine(text);
  } else {
    pending_ = text;
  }
}

void ProgressLine::Done() {
  if (!enabled_) return;
  if (terminal_) {
    if (shown_) std::fputc('\n', stderr);
    shown_ = false;
    return;
  }
  if (!pending_.empty()) WriteLine(pending_);
}

void ProgressLine::WriteLine(const std::string& text) {
  std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
  pending_.clear();  // after: `text` may be pending_ itself
}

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

std::string Number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string ClosureTimes(const TrialInfo& t) {
  std::string s;
  for (const ClosureEvent& c : t.closures) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%s%.1fs", s.empty() ? "" : ",", c.t_ms / 1000.0);
    s += buf;
  }
  return s.empty() ? "-" : s;
}

}  // namespace bc::app
