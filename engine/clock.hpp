#pragma once
// The loops' time base: a wall clock that paces real hardware at 10 Hz, or a
// virtual clock that advances a tick instantly so the simulator runs as fast
// as the CPU allows. Both count from 0 ms at construction.
#include <chrono>
#include <cstdint>

namespace bc {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Milliseconds since the clock started.
  virtual std::int64_t NowMs() const = 0;
  /// Block until the next tick is due (wall clock) or jump to it (virtual).
  /// Returns false when the tick came late: the previous tick overran its period.
  virtual bool WaitNextTick() = 0;
  /// Start counting ticks from now (the first WaitNextTick returns at once).
  virtual void Restart() = 0;
  virtual bool IsVirtual() const = 0;
};

/// Wall-clock pacing at a fixed period. A late tick is not made up: the
/// schedule restarts from the late moment, so a stall never causes a burst.
class WallClock final : public Clock {
 public:
  explicit WallClock(std::chrono::milliseconds period = std::chrono::milliseconds(100));
  std::int64_t NowMs() const override;
  bool WaitNextTick() override;
  void Restart() override;
  bool IsVirtual() const override { return false; }

 private:
  using SteadyClock = std::chrono::steady_clock;
  std::chrono::milliseconds period_;
  SteadyClock::time_point start_;
  SteadyClock::time_point next_;
  bool first_ = true;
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
