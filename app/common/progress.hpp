#pragma once
// Text for the terminal: a one-line progress display on stderr, and the
// formats the commands share.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

#include "engine/records.hpp"

namespace bc::app {

/// Progress of a long command on stderr. On a terminal one line is redrawn in
/// place ('\r') at most every 200 ms. Anywhere else (a file, a pipe, a job's
/// log) a whole line is written now and then: the first update, then at most
/// one every 10 s or each further 10% of `fraction`, a forced one, and the
/// last one at Done() if it was not written yet, so a log stays a few lines.
class ProgressLine {
 public:
  /// `terminal`: whether stderr is a terminal (isatty) unless said.
  explicit ProgressLine(bool enabled = true);
  ProgressLine(bool enabled, bool terminal) : enabled_(enabled), terminal_(terminal) {}
  ~ProgressLine() { Done(); }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Shows `text` unless the last one shown is too recent (see above); `force`
  /// shows it anyway. `fraction` (0..1, negative when unknown) is how far the
  /// work is, for the 10% steps off a terminal.
  void Update(const std::string& text, bool force = false, double fraction = -1.0);
  /// Ends the line (once); off a terminal writes the last text if it was held back.
  void Done();

 private:
  void WriteLine(const std::string& text);

  bool enabled_;
  bool terminal_;
  bool shown_ = false;  ///< on a terminal: a line is open
  std::chrono::steady_clock::time_point last_{};
  int decile_ = -1;      ///< off a terminal: the 10% step last written
  std::string pending_;  ///< off a terminal: the latest text not written yet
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
/// A number in at most 6 significant digits ("%.6g"), as a message quotes it.
std::string Number(double v);
/// A trial's gripper closures as "2.3s,7.9s" (seconds from its start), "-" for none.
std::string ClosureTimes(const TrialInfo& t);

}  // namespace bc::app
