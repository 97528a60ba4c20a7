#pragma once
// The loops' time base: a wall clock that paces real hardware at 10 Hz, or a
// virtual clock that advances a tick instantly so the simulator runs as fast
// as the CPU allows. Both count from 0 ms at construction.
#include <chrono>
#include <cstdint>
#include <optional>

namespace bc {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Milliseconds since the clock started.
  virtual std::int64_t NowMs() const = 0;
  /// Block until the next tick is due (wall clock) or jump to it (virtual).
  /// Returns false when the tick came late (LateTicks says by how many).
  virtual bool WaitNextTick() = 0;
  /// Start counting ticks from now (the first WaitNextTick returns at once).
  /// Clears LateTicks and WorstPeriodMs.
  virtual void Restart() = 0;
  virtual bool IsVirtual() const = 0;
  /// Tick slots missed since Restart: a tick that starts more than a tenth
  /// of a period after it was due counts once, plus once for every further
  /// whole period it missed. Always 0 on a virtual clock.
  virtual int LateTicks() const { return 0; }
  /// The longest time between the starts of two ticks since Restart, ms;
  /// empty before the second tick and on a virtual clock.
  virtual std::optional<double> WorstPeriodMs() const { return std::nullopt; }
};

/// Where a WallClock reads the time and sleeps. The default is the steady
/// clock; tests give a fake one whose time moves only when they say.
class TimeSource {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  virtual ~TimeSource() = default;
  virtual TimePoint Now() const = 0;
  virtual void SleepUntil(TimePoint t) = 0;
};

/// Wall-clock pacing at a fixed period. A tick's lateness is measured when
/// it actually starts, after the sleep, so a wake-up the scheduler delayed
/// counts as much as a tick whose work overran. A late tick is not made up:
/// the schedule restarts from the late moment, so a stall never causes a
/// burst. Not thread-safe (the loop's thread only).
class WallClock final : public Clock {
 public:
  explicit WallClock(std::chrono::milliseconds period = std::chrono::milliseconds(100));
  /// `time` must outlive the clock.
  WallClock(std::chrono::milliseconds period, TimeSource& time);
  std::int64_t NowMs() const override;
  bool WaitNextTick() override;
  void Restart() override;
  bool IsVirtual() const override { return false; }
  int LateTicks() const override { return late_ticks_; }
  std::optional<double> WorstPeriodMs() const override { return worst_period_ms_; }

 private:
  using TimePoint = TimeSource::TimePoint;
  std::chrono::milliseconds period_;
  TimeSource& time_;
  TimePoint start_;
  TimePoint next_;       // when the next tick is due
  TimePoint last_tick_;  // when the previous tick started
  bool first_ = true;
  int late_ticks_ = 0;
  std::optional<double> worst_period_ms_;
};

/// Simulated time: each WaitNextTick advances exactly one period.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::int64_t period_ms = 100) : period_ms_(period_ms) {}
  std::int64_t NowMs() const override { return now_ms_; }
  bool WaitNextTick() override;
  void Restart() override {
    now_ms_ = 0;
    first_ = true;
  }
  bool IsVirtual() const override { return true; }
  /// Advance by an arbitrary amount (tests, sub-tick sim steps).
  void Advance(std::int64_t ms) { now_ms_ += ms; }

 private:
  std::int64_t period_ms_;
  std::int64_t now_ms_ = 0;
  bool first_ = true;
};

}  // namespace bc
