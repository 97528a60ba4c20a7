#pragma once
// Text for the terminal: a one-line progress display on stderr, redrawn at
// most every 200 ms, and the formats the commands share.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace bc::app {

class ProgressLine {
 public:
  explicit ProgressLine(bool enabled = true) : enabled_(enabled) {}
  ~ProgressLine() { Done(); }
  /// Redraws with `text` unless the last redraw was under 200 ms ago.
  void Update(const std::string& text, bool force = false) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (!force && shown_ && now - last_ < std::chrono::milliseconds(200)) return;
    last_ = now;
    shown_ = true;
    std::fprintf(stderr, "\r%-100s", text.substr(0, 100).c_str());
    std::fflush(stderr);
  }
  /// Ends the line (once).
  void Done() {
    if (enabled_ && shown_) std::fputc('\n', stderr);
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_{};
};

/// "[#####.....]" of `width` cells for a fraction 0..1.
std::string Bar(double fraction, int width = 20);
/// "1m05s" / "12s".
std::string Duration(double seconds);
/// Unix epoch ms as local "YYYY-MM-DD HH:MM".
std::string LocalTime(std::int64_t unix_ms);
/// The same in UTC, with " UTC" appended (what a card or a paper states).
std::string UtcTime(std::int64_t unix_ms);
/// An MSE in rad^2 in the reports' unit, x1e-3, two decimals ("5.16").
std::string MilliMse(double mse);

}  // namespace bc::app
